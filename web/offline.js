// The page's side of the site's service worker (web/sw.js): registers it, and offers a new
// build when one is ready. Plain JavaScript beside the wasm, so that a build whose module fails
// to start can still be replaced by the next.
//
// Only a built site registers it: scripts/build-site.sh writes the build's hash into the meta
// tag impedance-build of index.html; in a checkout it reads "dev" and nothing happens.
//
// The page never runs two builds at once: when the worker serving it changes to another build
// (the update button here, or another tab's), the page reloads, so its workers (which load the
// module anew) always get the module of the page's own build.
const build = document.querySelector('meta[name="impedance-build"]')?.content;

function buildOf(worker) {
  return new Promise((resolve) => {
    if (!worker) return resolve(null);
    const channel = new MessageChannel();
    const timer = setTimeout(() => resolve(null), 3000);
    channel.port1.onmessage = (event) => {
      clearTimeout(timer);
      resolve(event.data && event.data.build);
    };
    worker.postMessage({ type: 'build' }, [channel.port2]);
  });
}

// The bar that offers the update: `take` makes the new build serve the page (then it reloads).
function offer(take) {
  let bar = document.getElementById('update');
  if (!bar) {
    bar = document.createElement('div');
    bar.id = 'update';
    bar.className = 'update';
    bar.setAttribute('role', 'status');
    const text = document.createElement('span');
    text.textContent = 'A new version of Impedance Lab is ready.';
    const button = document.createElement('button');
    button.type = 'button';
    button.id = 'update-reload';
    button.textContent = 'Reload';
    bar.append(text, button);
    document.body.append(bar);
  }
  bar.querySelector('button').onclick = take;
}

async function start() {
  const sw = navigator.serviceWorker;
  let reloading = false;
  sw.addEventListener('controllerchange', async () => {
    if (reloading) return;
    // The first visit's worker claiming this page serves its own build: nothing to do.
    if ((await buildOf(sw.controller)) === build) return;
    reloading = true;
    window.location.reload();
  });
  const reg = await sw.register('./sw.js', { updateViaCache: 'none' });
  const offerWaiting = (worker) => offer(() => worker.postMessage({ type: 'skip-waiting' }));
  const watch = (worker) => {
    if (!worker) return;
    worker.addEventListener('statechange', () => {
      if (worker.state === 'installed' && sw.controller) offerWaiting(worker);
    });
  };
  if (reg.waiting && sw.controller) offerWaiting(reg.waiting);
  watch(reg.installing);
  reg.addEventListener('updatefound', () => watch(reg.installing));
  // A page loaded from the network while another build was being installed: that build serves
  // the site now, a reload shows it.
  const serving = sw.controller ? await buildOf(sw.controller) : null;
  if (serving && serving !== build) offer(() => window.location.reload());
  // Look for a new build when the network comes back, and every hour.
  const update = () => reg.update().catch(() => {});
  window.addEventListener('online', update);
  setInterval(update, 3600 * 1000);
}

// Once the page shows its first run (body[data-ready="1"]), so that the worker's install (it
// fetches and hashes the whole site) does not compete with the page's start for the network
// and the CPU; 5 s after the load at the latest, so that a build whose module fails to start
// still gets a worker, and with it the next build.
if (build && build !== 'dev' && 'serviceWorker' in navigator) {
  let started = false;
  const go = () => {
    if (started) return;
    started = true;
    start().catch((err) => console.warn('Impedance Lab works online only here:', err));
  };
  const ready = () => document.body && document.body.dataset.ready === '1';
  const afterLoad = () => {
    if (ready()) return go();
    const seen = new MutationObserver(() => {
      if (ready()) {
        seen.disconnect();
        go();
      }
    });
    seen.observe(document.body, { attributes: true, attributeFilter: ['data-ready'] });
    setTimeout(() => {
      seen.disconnect();
      go();
    }, 5000);
  };
  if (document.readyState === 'complete') afterLoad();
  else window.addEventListener('load', afterLoad, { once: true });
}
