//! `impedance-lab sweep merge A.csv B.csv ...`: the shards of one sweep back into its unsharded
//! output, byte for byte (the core's [`impedance_core::sweep::merge`], streamed: one line per
//! shard in memory).

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

/// `impedance-lab sweep merge`.
pub fn merge(files: &[PathBuf], dest: &str) -> Result<ExitCode> {
    let mut shards = Vec::with_capacity(files.len());
    for f in files {
        let file =
            File::open(f).with_context(|| format!("cannot open the shard {}", f.display()))?;
        shards.push((f.display().to_string(), BufReader::new(file).lines()));
    }
    let mut w: Box<dyn Write> = if dest == "-" {
        Box::new(BufWriter::new(std::io::stdout().lock()))
    } else {
        let f = File::create(dest).with_context(|| format!("cannot create the output {dest}"))?;
        Box::new(BufWriter::new(f))
    };
    // A closed pipe (`| head`) is the reader's choice, not an error: stop writing quietly.
    let mut closed = false;
    let rows = impedance_core::sweep::merge(shards, |line| {
        if closed {
            return Ok(());
        }
        match w
            .write_all(line.as_bytes())
            .and_then(|()| w.write_all(b"\n"))
        {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                closed = true;
                Ok(())
            }
            r => r,
        }
    })?;
    match w.flush() {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        r => r.context("writing the merged rows")?,
    }
    eprintln!("merged {} shard(s): {rows} runs", files.len());
    Ok(ExitCode::SUCCESS)
}
