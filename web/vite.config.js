// The page is served by `rovbench view|live` from whatever directory the build lands in, at "/",
// so every asset URL is relative and nothing is fetched from outside at run time.
import { defineConfig } from 'vite';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));

export default defineConfig({
  root: here,
  base: './',
  build: {
    // The C++ build points this at its own output tree; a plain `npm run build` stays in web/.
    outDir: process.env.ROVBENCH_WEB_OUT ? path.resolve(process.env.ROVBENCH_WEB_OUT) : 'dist',
    emptyOutDir: true,
    // three.js alone is ~700 kB; the page is loaded from localhost, so one chunk is fine.
    chunkSizeWarningLimit: 1500,
  },
});
