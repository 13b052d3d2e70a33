# The image of cluster/k8s-sweep-job.yaml: a release build of impedance-lab on a slim Debian.
#   cargo build --release -p impedance-lab
#   docker build -f cluster/Dockerfile -t impedance-lab:latest .
FROM debian:12-slim
COPY target/release/impedance-lab /usr/local/bin/impedance-lab
ENTRYPOINT ["impedance-lab"]
