// The player's webview: the film list, and the picture stepping through the frames at the film's fps
// with a slider (a GIF is shown as an image: the browser plays it at its own delays).
interface FilmEntry { path: string; label: string; kind: string; frames: number }
type Msg =
  | { type: "films"; films: FilmEntry[] }
  | { type: "play"; path: string; resume: boolean; label: string; kind: string; frames: string[]; fps: number }
  | { type: "message"; text: string; error: boolean };

/** What the webview made again (Reload Webviews, a window reload) takes back: the film (the panel's
 * serializer plays it again), the frame and whether it played. */
interface Saved { path: string; index: number; playing: boolean }
declare function acquireVsCodeApi(): { postMessage(m: unknown): void; getState(): Saved | undefined; setState(s: Saved): void };
const api = acquireVsCodeApi();
const list = document.getElementById("films") as HTMLDivElement;
const picture = document.getElementById("picture") as HTMLImageElement;
const slider = document.getElementById("frame") as HTMLInputElement;
const label = document.getElementById("frame-label") as HTMLSpanElement;
const playBtn = document.getElementById("play") as HTMLButtonElement;
const message = document.getElementById("message") as HTMLSpanElement;

let film: Extract<Msg, { type: "play" }> | null = null;
let index = 0;
let playing = false;
let timer: number | undefined;

function show(i: number): void {
  if (!film || film.frames.length === 0) return;
  index = Math.min(film.frames.length - 1, Math.max(0, i));
  picture.src = film.frames[index];
  slider.value = String(index);
  label.textContent = film.kind === "gif" ? `${film.label} (GIF)`
    : `${film.label}: frame ${index + 1} / ${film.frames.length} at ${film.fps.toFixed(2)} fps`;
  document.body.dataset.frame = String(index);
  api.setState({ path: film.path, index, playing });
}

function setPlaying(p: boolean): void {
  playing = p && !!film && film.kind !== "gif" && film.frames.length > 1;
  playBtn.textContent = playing ? "⏸" : "▶";
  window.clearInterval(timer);
  if (playing && film) timer = window.setInterval(() => show((index + 1) % film!.frames.length), 1000 / film.fps);
  if (film) api.setState({ path: film.path, index, playing });
}

playBtn.addEventListener("click", () => setPlaying(!playing));
slider.addEventListener("input", () => { setPlaying(false); show(Number(slider.value)); });
document.getElementById("refresh")!.addEventListener("click", () => api.postMessage({ type: "refresh" }));

window.addEventListener("message", (ev: MessageEvent<Msg>) => {
  const m = ev.data;
  switch (m.type) {
    case "films":
      list.replaceChildren();
      if (m.films.length === 0) list.textContent = "No films yet: FDD: Render Film makes one.";
      for (const f of m.films) {
        const b = document.createElement("button");
        b.className = "film"; b.dataset.path = f.path; b.dataset.kind = f.kind;
        b.textContent = `${f.label}${f.frames ? ` (${f.frames} frames)` : ""}`;
        b.title = f.path;
        b.addEventListener("click", () => {
          for (const x of list.querySelectorAll(".film")) x.classList.toggle("selected", x === b);
          api.postMessage({ type: "open", path: f.path });
        });
        list.append(b);
      }
      return;
    case "play":
      film = m;
      message.textContent = "";
      slider.max = String(Math.max(0, m.frames.length - 1));
      slider.disabled = m.kind === "gif";
      document.body.dataset.playing = m.label;
      {
        const saved = api.getState();
        const again = m.resume && saved?.path === m.path;
        show(again ? saved.index : 0);
        setPlaying(again ? saved.playing : true);
      }
      return;
    case "message":
      message.textContent = m.text;
      message.classList.toggle("error", m.error);
      return;
  }
});
api.postMessage({ type: "ready" });
