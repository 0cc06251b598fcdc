// The CS tree view in the explorer: a TreeDataProvider over csItems() of the active .fdd document's
// fdd/scene, refreshed after edits; selecting an item with a range reveals it in the text.
import * as vscode from "vscode";
import { ViewHost, fetchScene } from "../views/host";
import { CsItem, csItems } from "./items";

const ICONS: Record<CsItem["kind"], string> = { ambient: "lightbulb", camera: "device-camera", object: "symbol-class",
  key: "key", positioned: "references" };

export class CsTreeProvider implements vscode.TreeDataProvider<CsItem>, vscode.Disposable {
  private readonly changed = new vscode.EventEmitter<CsItem | undefined>();
  readonly onDidChangeTreeData = this.changed.event;
  private roots: CsItem[] = [];
  private uri: string | undefined;
  private timer: NodeJS.Timeout | undefined;
  private readonly subs: vscode.Disposable[];

  constructor(private readonly host: ViewHost) {
    this.subs = [
      vscode.window.onDidChangeActiveTextEditor(() => this.follow()),
      vscode.workspace.onDidChangeTextDocument((e) => { if (e.document.uri.toString() === this.uri) this.soon(); }),
    ];
    this.follow();
  }

  dispose(): void {
    if (this.timer) clearTimeout(this.timer);
    for (const s of this.subs) s.dispose();
    this.changed.dispose();
  }

  private follow(): void {
    const doc = vscode.window.activeTextEditor?.document;
    if (doc?.languageId !== "fdd") return; // keep the last .fdd's tree while another editor is active
    this.uri = doc.uri.toString();
    void vscode.commands.executeCommand("setContext", "fdd.csTree.active", true);
    this.soon(0);
  }

  private soon(ms = 200): void {
    if (this.timer) clearTimeout(this.timer);
    this.timer = setTimeout(() => void this.refresh(), ms);
  }

  /** Fetches the scene again (also after the server started). */
  async refresh(): Promise<void> {
    if (!this.uri) return;
    try {
      this.roots = csItems(await fetchScene(this.host, this.uri));
    } catch (e) {
      this.host.log.appendLine(`CS tree: ${(e as Error).message}`);
      return;
    }
    this.changed.fire(undefined);
  }

  getChildren(item?: CsItem): CsItem[] {
    return item ? item.children : this.roots;
  }

  getTreeItem(item: CsItem): vscode.TreeItem {
    const t = new vscode.TreeItem(item.label, item.children.length
      ? (item.kind === "object" || item.kind === "camera" ? vscode.TreeItemCollapsibleState.Expanded : vscode.TreeItemCollapsibleState.Collapsed)
      : vscode.TreeItemCollapsibleState.None);
    t.description = item.description;
    t.iconPath = new vscode.ThemeIcon(ICONS[item.kind]);
    t.contextValue = item.kind;
    if (item.range && this.uri) {
      t.command = { command: "fdd.csTree.reveal", title: "Show in the text", arguments: [this.uri, item.range] };
    }
    return t;
  }
}
