"""``drumseg explore [--port N] [--no-browser]``: the interactive page on 127.0.0.1."""

from __future__ import annotations

from .common import add_verb, need

__all__ = ["register", "run"]


def register(subparsers):
    p = add_verb(subparsers, "explore", "the interactive page on 127.0.0.1 (needs drumseg[app])",
                 "Serve a page on 127.0.0.1 with sliders for a scene's parameters, Phi and fill: the drum "
                 "cross-section, the profiles, the metrics, a map and fits to a measured profile.")
    p.add_argument("--port", type=int, default=5006, help="TCP port on 127.0.0.1 [5006]")
    p.add_argument("--no-browser", action="store_true", help="do not open the page in a browser")
    p.add_argument("--scene", default="surface", help="scene the page starts with [surface]")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port must be an integer in [1, 65535], got {args.port}")
    need("panel", "app", "drumseg explore")
    from ..explorer import state
    from ..explorer.app import serve

    if args.scene not in state.scenes():
        raise ValueError(f"--scene must be one of {list(state.scenes())}, got {args.scene!r}")
    print(f"drumseg explore: serving http://127.0.0.1:{args.port}/ (Ctrl-C to stop)", flush=True)
    serve(port=args.port, show=not args.no_browser)
    return 0
