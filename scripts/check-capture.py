#!/usr/bin/python3
"""Opens a RenderDoc capture with RenderDoc's Python module, replays it, and
prints what a test checks, as one JSON object: the marker (label) tree's
names, the draw and dispatch actions, the vkCmdPushConstants calls per
pass, the indirect draws, and the named resources.

With --events it prints RenderDoc's event list instead: one line per
action, indented by marker depth, as the Event Browser shows it.

Run it with the system Python (/usr/bin/python3), where Debian's
python3-renderdoc installs the module.
"""
import json
import sys

import renderdoc as rd


def walk(actions, sf, path, out):
    for a in actions:
        name = a.GetName(sf)
        flags = a.flags
        here = path + [name] if flags & rd.ActionFlags.PushMarker else path
        if flags & rd.ActionFlags.Drawcall:
            out["draws"].append({
                "name": name,
                "path": path,
                "indexed": bool(flags & rd.ActionFlags.Indexed),
                "indirect": bool(flags & rd.ActionFlags.Indirect),
                "indices": a.numIndices,
                "instances": a.numInstances,
                "push_constants": sum(1 for e in a.events if sf.chunks[e.chunkIndex].name == "vkCmdPushConstants"),
            })
        if flags & rd.ActionFlags.Dispatch:
            out["dispatches"].append({"name": name, "path": path, "groups": list(a.dispatchDimension)})
        if flags & rd.ActionFlags.PushMarker:
            out["markers"].append("/".join(here))
        walk(a.children, sf, here, out)


def events(actions, sf, depth, lines):
    for a in actions:
        lines.append(f"{a.eventId:>5}  {'  ' * depth}{a.GetName(sf)}")
        events(a.children, sf, depth + 1, lines)


def main(path, event_list=False):
    rd.InitialiseReplay(rd.GlobalEnvironment(), [])
    cap = rd.OpenCaptureFile()
    result = cap.OpenFile(path, "", None)
    if result != rd.ResultCode.Succeeded:
        raise SystemExit(f"{path}: cannot open the capture: {result}")
    if cap.LocalReplaySupport() != rd.ReplaySupport.Supported:
        raise SystemExit(f"{path}: no local replay support")
    result, ctrl = cap.OpenCapture(rd.ReplayOptions(), None)
    if result != rd.ResultCode.Succeeded:
        raise SystemExit(f"{path}: replay failed: {result}")
    sf = ctrl.GetStructuredFile()
    if event_list:
        lines = []
        events(ctrl.GetRootActions(), sf, 0, lines)
        print("\n".join(lines))
        return
    out = {"markers": [], "draws": [], "dispatches": []}
    walk(ctrl.GetRootActions(), sf, [], out)
    # Replaying to the last event is what a user does on opening it.
    ctrl.SetFrameEvent(max(a.eventId for a in ctrl.GetRootActions()), True)
    out["chunks"] = {}
    for c in sf.chunks:
        out["chunks"][c.name] = out["chunks"].get(c.name, 0) + 1
    out["resources"] = sorted({r.name for r in ctrl.GetResources()})
    out["textures"] = sorted({r.name for r in ctrl.GetResources() if r.type == rd.ResourceType.Texture})
    ctrl.Shutdown()
    cap.Shutdown()
    rd.ShutdownReplay()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], "--events" in sys.argv[2:])
