// The one time source the preview, the track view and the director share, per document: whoever moves
// the time (the preview's slider or playback, the track view's cursor, the director's scrubber) sets
// it here and every other view follows. Plain TypeScript (no VS Code), unit-tested.

export type TimeListener = (uri: string, time: number, source: string) => void;

export class SharedTime {
  private readonly times = new Map<string, number>();
  private readonly listeners = new Set<TimeListener>();

  get(uri: string): number {
    return this.times.get(uri) ?? 0;
  }

  /** Sets the time of `uri`; listeners hear of a change (never of a repeat of the same time), with the
   * source so that a view does not echo its own move back to itself. */
  set(uri: string, time: number, source: string): void {
    if (!Number.isFinite(time)) throw new Error(`shared time: ${time} is not a number of seconds`);
    const old = this.times.get(uri);
    if (old !== undefined && Math.abs(old - time) < 1e-9) return;
    this.times.set(uri, time);
    for (const l of [...this.listeners]) l(uri, time, source);
  }

  onChange(l: TimeListener): { dispose(): void } {
    this.listeners.add(l);
    return { dispose: () => { this.listeners.delete(l); } };
  }
}
