// Running the fddc CLI (README's CLI table) for the render, film, cross-check and export commands:
// the argument lists, the process with cancellation, and the diagnostics it prints (so a failure is
// shown with its position). No VS Code imports.
import { spawn } from "child_process";
import type { Command } from "./discovery";

export interface CliDiagnostic { file: string; line: number; column: number; severity: "error" | "warning"; code: string; message: string }

const DIAG_RE = /^(.*?):(\d+):(\d+): (error|warning) ([A-Z]\d{3}): (.*)$/;

/** The diagnostics in fddc's human output (`FILE:LINE:COL: error E101: message`, 1-based). */
export function parseDiagnostics(output: string): CliDiagnostic[] {
  const out: CliDiagnostic[] = [];
  for (const line of output.split(/\r?\n/)) {
    const m = DIAG_RE.exec(line);
    if (m) out.push({ file: m[1], line: Number(m[2]), column: Number(m[3]), severity: m[4] as "error" | "warning", code: m[5], message: m[6] });
  }
  return out;
}

/** The message a person sees for a failed run: the first error with its position, else the last line. */
export function failureMessage(what: string, stderr: string, code: number | null): string {
  const first = parseDiagnostics(stderr).find((d) => d.severity === "error");
  if (first) return `${what} failed: ${first.code} at line ${first.line}, column ${first.column}: ${first.message}`;
  const lines = stderr.trim().split(/\r?\n/).filter((l) => l.trim() !== "");
  const last = lines.length ? lines[lines.length - 1] : `exit code ${code}`;
  return `${what} failed: ${last}`;
}

export interface RenderOptions { size: string; spp: number }

const sizeArgs = (o: RenderOptions): string[] => (o.size ? ["--size", o.size] : []);
const fmt = (t: number): string => String(Math.round(t * 1e6) / 1e6);

export function renderFrameArgs(file: string, time: number, out: string, o: RenderOptions): string[] {
  return ["render", file, "-o", out, "--time", fmt(time), "--shading", "phong", "--spp", String(o.spp), ...sizeArgs(o)];
}

export function renderFilmArgs(file: string, start: number, end: number, frames: number, dir: string, o: RenderOptions): string[] {
  if (!(frames >= 1)) throw new Error(`a film needs at least one frame, got ${frames}`);
  return ["render", file, "--frames", `${fmt(start)}:${fmt(end)}:${frames}`, "-o", `${dir}/%04d.png`,
    "--preview", `${dir}/preview.gif`, "--contact-sheet", `${dir}/contact.png`, "--no-progress",
    "--spp", String(o.spp), ...sizeArgs(o)];
}

export function crosscheckArgs(file: string, time: number, dir: string, o: RenderOptions): string[] {
  return ["crosscheck", file, "--time", fmt(time), "--json", "--out", dir, "--spp", String(o.spp), ...sizeArgs(o)];
}

export function mitsubaArgs(file: string, time: number, out: string): string[] {
  return ["mitsuba", file, "--time", fmt(time), "-o", out];
}

export interface CrosscheckJson {
  time: number; psnr: number; mean_abs_error: number; flip: number; variant: string; threshold_db: number;
  passed: boolean; size: [number, number]; spp: number; notes: string[]; paths: Record<string, string>;
}

/** `fddc crosscheck --json` output; throws when it is not that shape. */
export function parseCrosscheck(stdout: string): CrosscheckJson {
  let j: unknown;
  try {
    j = JSON.parse(stdout);
  } catch {
    throw new Error("fddc crosscheck --json printed no JSON");
  }
  const r = j as CrosscheckJson;
  for (const k of ["psnr", "flip", "mean_abs_error", "threshold_db"] as const) {
    if (typeof r[k] !== "number") throw new Error(`fddc crosscheck --json: '${k}' is missing`);
  }
  if (typeof r.paths !== "object" || r.paths === null || !r.paths.engine || !r.paths.mitsuba || !r.paths.diff) {
    throw new Error("fddc crosscheck --json: the image paths are missing (was --out given?)");
  }
  return r;
}

export interface RunResult { code: number | null; stdout: string; stderr: string; cancelled: boolean }

export interface Cancel { onCancel(fn: () => void): void }

/** Runs fddc; resolves with its output (a non-zero exit is a result, not an exception). Cancelling kills
 * the process group (film renders start worker processes). */
export function runFddc(fddc: Command, args: string[], cwd: string, cancel?: Cancel): Promise<RunResult> {
  return new Promise((resolve, reject) => {
    const child = spawn(fddc.command, [...fddc.args, ...args], { cwd, detached: process.platform !== "win32",
      env: { ...process.env, PYTHONUNBUFFERED: "1" } });
    let stdout = "", stderr = "", cancelled = false;
    child.stdout.on("data", (d: Buffer) => { stdout += d.toString(); });
    child.stderr.on("data", (d: Buffer) => { stderr += d.toString(); });
    child.on("error", (e) => reject(new Error(`cannot start ${fddc.command}: ${e.message}`)));
    child.on("close", (code) => resolve({ code, stdout, stderr, cancelled }));
    cancel?.onCancel(() => {
      cancelled = true;
      try {
        if (child.pid !== undefined && process.platform !== "win32") process.kill(-child.pid, "SIGTERM");
        else child.kill("SIGTERM");
      } catch { /* already gone */ }
    });
  });
}
