// The page's service worker: after one visit the page works offline. Network first (a new
// build is seen at once when online), the cache when the network fails. Every same-origin GET
// under this worker's folder is cached as it passes; the bundle, the design worker and its
// solver are fetched into the cache at install, so a design can run offline too.
const CACHE = "bladesim-v1";
const CORE = [
  "./",
  "./index.html",
  "./bladesim.js",
  "./bladesim_bg.wasm",
  "./design-worker.js",
  "./lmi-wasi.mjs",
  "./bladesim_lmi.wasm",
];

self.addEventListener("install", (event) => {
  event.waitUntil(
    caches.open(CACHE).then((c) => c.addAll(CORE)).then(() => self.skipWaiting()),
  );
});

self.addEventListener("activate", (event) => {
  event.waitUntil(self.clients.claim());
});

self.addEventListener("fetch", (event) => {
  const req = event.request;
  if (req.method !== "GET" || new URL(req.url).origin !== self.location.origin) return;
  event.respondWith(
    fetch(req)
      .then((res) => {
        if (res.ok) {
          const copy = res.clone();
          caches.open(CACHE).then((c) => c.put(req, copy));
        }
        return res;
      })
      .catch(async () => {
        const hit = await caches.match(req, { ignoreSearch: true });
        if (hit) return hit;
        throw new Error(`offline and not cached: ${req.url}`);
      }),
  );
});
