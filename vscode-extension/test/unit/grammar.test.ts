// Every scope the generated grammar can give is asserted by at least one grammar test case
// (test/grammar/*.fdd, run by vscode-tmgrammar-test), so no colour goes untested.
import assert from "node:assert/strict";
import { readFileSync, readdirSync } from "node:fs";
import * as path from "node:path";
import { test } from "node:test";

const root = path.resolve(__dirname, "..");
const grammar = JSON.parse(readFileSync(path.join(root, "syntaxes", "fdd.tmLanguage.json"), "utf8"));

function scopes(node: unknown, out: Set<string>): Set<string> {
  if (Array.isArray(node)) node.forEach((n) => scopes(n, out));
  else if (node && typeof node === "object") {
    for (const [k, v] of Object.entries(node)) {
      if ((k === "name" || k === "contentName") && typeof v === "string" && v.endsWith(".fdd")) out.add(v);
      else scopes(v, out);
    }
  }
  return out;
}

test("every grammar scope is asserted in the grammar test cases", () => {
  const dir = path.join(root, "test", "grammar");
  const asserted = new Set<string>();
  for (const f of readdirSync(dir).filter((x) => x.endsWith(".fdd"))) {
    for (const line of readFileSync(path.join(dir, f), "utf8").split("\n")) {
      const m = /^#\s*(?:\^+|<-+)\s+(.*)$/.exec(line);
      if (m) for (const s of m[1].split(/\s+/)) if (!s.startsWith("-")) asserted.add(s);
    }
  }
  const all = [...scopes(grammar.repository, new Set()), ...scopes(grammar.patterns, new Set())];
  const missing = all.filter((s) => !asserted.has(s));
  assert.deepEqual(missing, [], `scopes no test case asserts: ${missing.join(", ")}`);
});
