"""The ``render`` and ``validate`` subcommands (argparse only: parse, call, print).

``radiometry render SCENE.toml -o out.png [--shading flat|gouraud|phong] [--model phong|blinn]
[--exposure E] [--srgb]`` and ``radiometry validate SCENE.toml --renderer raster [--tol T]
[--error-map PATH] [--shading ...]``. Handlers return the exit status; bad input raises
``ValueError`` with a one-line "FILE: field: what" message, which the main CLI prints.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_subcommands", "render_command", "validate_command"]


def add_subcommands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``render`` and ``validate`` on the main parser's subparsers."""
    r = subparsers.add_parser("render", help="rasterize a render scene to a PNG",
                              description="Rasterize a render scene (TOML) to a PNG.")
    r.add_argument("scene", metavar="SCENE.toml")
    r.add_argument("-o", "--output", required=True, metavar="OUT.png")
    r.add_argument("--shading", choices=("flat", "gouraud", "phong"), default=None,
                   help="shading frequency (default: the scene's, else phong)")
    r.add_argument("--model", choices=("phong", "blinn"), default=None,
                   help="specular model (default: the scene's, else blinn)")
    r.add_argument("--exposure", type=float, default=None, metavar="E",
                   help="multiply the linear image by E before writing")
    r.add_argument("--srgb", action="store_true", default=None,
                   help="encode with the sRGB transfer curve")
    r.set_defaults(func=render_command)
    v = subparsers.add_parser(
        "validate", help="compare a renderer with the analytic irradiance, pixel by pixel",
        description="Render a scene and compare every covered pixel with ka*Ia + kd*E from the "
                    "lights' closed forms at that pixel's world position and normal.")
    v.add_argument("scene", metavar="SCENE.toml")
    v.add_argument("--renderer", choices=("raster", "mitsuba", "radiance"), default="raster",
                   help="raster: this package's rasterizer on a render scene; mitsuba, radiance: "
                        "export a problem file to the peer, run it and compare (extra 'peers')")
    v.add_argument("--quality", choices=("low", "medium", "high"), default="low",
                   help="peer renderers: sample counts and settings")
    v.add_argument("--direct", action="store_true",
                   help="peer renderers: compare the direct irradiance only")
    v.add_argument("--tol", type=float, default=None, metavar="T",
                   help="largest allowed relative error (raster: default 1e-10; peers: a pure "
                        "relative tolerance, atol 0)")
    v.add_argument("--rtol", type=float, default=None, metavar="R",
                   help="peer renderers: pass when |m - e| <= atol*peak + rtol*|e| (default: "
                        "per renderer, quality and term, printed with its reason)")
    v.add_argument("--atol", type=float, default=None, metavar="A",
                   help="peer renderers: absolute tolerance as a fraction of the peak |e|")
    v.add_argument("--error-map", default=None, metavar="PATH",
                   help="write the error map PNG (peers: the error along the surface)")
    v.add_argument("--shading", choices=("flat", "gouraud", "phong"), default=None)
    v.set_defaults(func=validate_command)


def render_command(args: argparse.Namespace) -> int:
    """Handler of ``render``: exit status 0."""
    from radiometry.raster.pipeline import write_png
    from radiometry.raster.scene import load_scene, render_scene

    scene = load_scene(args.scene)
    exposure = scene.exposure if args.exposure is None else args.exposure
    if not exposure > 0.0 or exposure == float("inf"):
        raise ValueError(f"{args.scene}: --exposure: must be a finite number > 0 "
                         f"(got {args.exposure!r})")
    result = render_scene(scene, shading=args.shading, model=args.model)
    srgb = scene.srgb if args.srgb is None else args.srgb
    try:
        write_png(args.output, result.image, exposure, srgb)
    except OSError as err:
        raise ValueError(f"{args.output}: cannot write: {err.strerror or err}") from None
    gb = result.gbuffer
    print(f"{args.output}: {gb.width}x{gb.height}, {gb.pixels.size} covered pixels, "
          f"{result.geometry.faces.shape[0]} triangles, {result.shading} shading, "
          f"{result.model} model")
    return 0


def validate_command(args: argparse.Namespace) -> int:
    """Handler of ``validate``: exit status 0 when max_rel_err <= tol, else 1."""
    from radiometry.raster.scene import load_scene, validate, write_error_map

    if args.tol is not None and not args.tol > 0.0:
        raise ValueError(f"{args.scene}: --tol: must be > 0 (got {args.tol!r})")
    if args.renderer != "raster":
        from radiometry.export.cli import validate_with_peer

        return validate_with_peer(args)
    if args.atol is not None:
        raise ValueError(f"{args.scene}: --atol: applies to the peer renderers only (the "
                         "rasterizer is judged by its relative error, --tol)")
    tol = next(t for t in (args.tol, args.rtol, 1e-10) if t is not None)
    if not tol > 0.0:
        raise ValueError(f"{args.scene}: --rtol: must be > 0 (got {tol!r})")
    scene = load_scene(args.scene)
    result, _ = validate(scene, shading=args.shading)
    if args.error_map:
        try:
            write_error_map(result, args.error_map, f"{scene.title}: relative error")
        except OSError as err:
            raise ValueError(f"{args.error_map}: cannot write: {err.strerror or err}") from None
        print(f"error map: {args.error_map}")
    status = "PASS" if result.max_rel_err <= tol else "FAIL"
    print(f"{scene.title}: {len(scene.lights)} lights, {len(scene.meshes)} meshes, "
          f"{args.shading or scene.shading} shading")
    print(f"max relative error  {result.max_rel_err:.3e}")
    print(f"mean relative error {result.mean_rel_err:.3e}")
    print(f"p95 relative error  {result.p95_rel_err:.3e}")
    print(f"{status} at tol={tol:.1e}")
    print(result.summary())
    sys.stdout.flush()
    return 0 if status == "PASS" else 1
