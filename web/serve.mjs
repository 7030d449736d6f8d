// Serves web/dist (or the folder given by --dir) on http://127.0.0.1:<port> with the right MIME
// types (application/wasm for .wasm) and no caching. Loopback only. Used by web/serve.sh and by
// the browser tests (import { serve } from "../../web/serve.mjs").
//   node web/serve.mjs [--port 8080] [--dir web/dist] [--host 127.0.0.1]
import { createServer } from "node:http";
import { readFile, stat } from "node:fs/promises";
import { extname, join, normalize, resolve, sep } from "node:path";
import { fileURLToPath } from "node:url";

const MIME = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".png": "image/png",
  ".svg": "image/svg+xml",
  ".csv": "text/csv; charset=utf-8",
  ".txt": "text/plain; charset=utf-8",
};

/** Starts the server; resolves to { server, url } once it listens. Port 0 picks a free port. */
export function serve({ dir, port = 8080, host = "127.0.0.1", prefix = "/" }) {
  const root = resolve(dir);
  const server = createServer(async (req, res) => {
    try {
      let path = decodeURIComponent(new URL(req.url, "http://x").pathname);
      // Served under a subpath (as on a static host's project folder): only that folder exists.
      if (prefix !== "/") {
        if (!path.startsWith(prefix)) {
          res.writeHead(404, { "Content-Type": "text/plain" }).end("not found");
          return;
        }
        path = `/${path.slice(prefix.length)}`;
      }
      let file = normalize(join(root, path));
      if (file !== root && !file.startsWith(root + sep)) {
        res.writeHead(403).end("forbidden");
        return;
      }
      if ((await stat(file).catch(() => null))?.isDirectory()) file = join(file, "index.html");
      const body = await readFile(file);
      res.writeHead(200, {
        "Content-Type": MIME[extname(file)] ?? "application/octet-stream",
        "Cache-Control": "no-store",
      });
      res.end(req.method === "HEAD" ? undefined : body);
    } catch {
      res.writeHead(404, { "Content-Type": "text/plain" }).end("not found");
    }
  });
  return new Promise((ok, fail) => {
    server.once("error", fail);
    server.listen(port, host, () => {
      const url = `http://${host}:${server.address().port}${prefix}`;
      ok({ server, url });
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const arg = (name, dflt) => {
    const i = process.argv.indexOf(`--${name}`);
    return i > 0 ? process.argv[i + 1] : dflt;
  };
  const here = fileURLToPath(new URL(".", import.meta.url));
  const { url } = await serve({
    dir: arg("dir", join(here, "dist")),
    port: Number(arg("port", process.env.PORT ?? 8080)),
    host: arg("host", "127.0.0.1"),
  });
  console.log(`bladesim: serving on ${url}  (Ctrl-C stops)`);
}
