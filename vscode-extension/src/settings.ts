// The extension's settings, read once into a plain object (tests build one by hand) and passed to the
// server as its initialization options.

export interface FddSettings {
  serverPath: string;
  serverArgs: string[];
  trace: "off" | "messages" | "verbose";
  debounceMs: number;
  maxFrames: number;
  renderSize: string;
  renderSpp: number;
  filmFrames: number;
  warnings: boolean;
}

/** A VS Code WorkspaceConfiguration's `get`, narrowed to what we need. */
export type ConfigGet = <T>(key: string, fallback: T) => T;

function clamp(x: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, x));
}

export function readSettings(get: ConfigGet): FddSettings {
  const trace = get<string>("trace.server", "off");
  if (trace !== "off" && trace !== "messages" && trace !== "verbose") {
    throw new Error(`fdd.trace.server must be off, messages or verbose, not '${trace}'`);
  }
  const size = get<string>("render.size", "").trim();
  if (size !== "" && !/^\d+x\d+$/.test(size)) throw new Error(`fdd.render.size must be WxH (e.g. 640x480), not '${size}'`);
  const args = get<unknown>("server.args", []);
  if (!Array.isArray(args) || !args.every((a) => typeof a === "string")) {
    throw new Error("fdd.server.args must be a list of strings");
  }
  return {
    serverPath: get<string>("server.path", ""),
    serverArgs: args as string[],
    trace,
    debounceMs: clamp(Number(get<number>("preview.debounceMs", 200)), 150, 300),
    maxFrames: clamp(Math.round(Number(get<number>("preview.maxFrames", 301))), 2, 2000),
    renderSize: size,
    renderSpp: Math.max(1, Math.round(Number(get<number>("render.spp", 4)))),
    filmFrames: Math.max(0, Math.round(Number(get<number>("render.filmFrames", 0)))),
    warnings: get<boolean>("diagnostics.warnings", true),
  };
}

/** What the server receives in `initialize` (and again on a configuration change). */
export function initializationOptions(s: FddSettings): Record<string, unknown> {
  return {
    diagnostics: { warnings: s.warnings },
    preview: { maxFrames: s.maxFrames },
    render: { size: s.renderSize || null, spp: s.renderSpp },
  };
}
