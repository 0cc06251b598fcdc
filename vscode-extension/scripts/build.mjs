// Bundles the extension (node, CommonJS, vscode external) and the preview's webview script (browser)
// with esbuild; `--tests` bundles each test/unit/*.test.ts for Node's test runner instead.
import { build } from "esbuild";
import { mkdirSync, readdirSync } from "fs";
mkdirSync("../build", { recursive: true });

const production = process.argv.includes("--production");
const common = { bundle: true, sourcemap: !production, minify: production, logLevel: "warning" };

if (process.argv.includes("--tests")) {
  const tests = readdirSync("test/unit").filter((f) => f.endsWith(".test.ts")).map((f) => `test/unit/${f}`);
  await build({ ...common, entryPoints: tests, outdir: "out-test", platform: "node", format: "cjs", target: "node20",
    external: ["vscode"], sourcemap: true, minify: false });
} else {
  await build({ ...common, entryPoints: ["src/extension.ts"], outfile: "out/extension.js", platform: "node", format: "cjs",
    target: "node20", external: ["vscode"] });
  await build({ ...common, entryPoints: ["src/webview/main.ts"], outfile: "out/webview.js", platform: "browser",
    format: "iife", target: "es2022" });
  // The track view's, the director's and the player's webviews (docs/extension.md).
  for (const [src, out] of [["src/trackview/webview.ts", "trackview.js"], ["src/director/webview.ts", "director.js"],
    ["src/player/webview.ts", "player.js"]]) {
    await build({ ...common, entryPoints: [src], outfile: `out/${out}`, platform: "browser", format: "iife", target: "es2022" });
  }
}
