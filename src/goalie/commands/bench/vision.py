"""`goalie bench vision`: the vision pipeline against ground truth.

`--frames N --seed S`: N rendered frames from random keeper poses, head angles and balls in the
own half, scored against the simulator's exact truth (features within 4 m); `--lower-frames M`
also M lower-camera views with the ball near the feet (`ball_lower`); `robots`: field robots
found by the ball network's robot class (`vision.ball_detector = "cnn"`).
`--dataset DIR --format voc|yolo|coco`: labelled real images (every ball reported against every
labelled box, IoU >= 0.5 is a hit; `ball_best_per_image` the best one per image; the field
boundary where segmentation masks exist)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def _print_table(title: str, results: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    cols = (
        "precision",
        "recall",
        "median_px",
        "p95_px",
        "median_m",
        "type_accuracy",
        "tp",
        "fp",
        "fn",
    )
    table.add_column("feature")
    for c in cols:
        table.add_column(c, justify="right")
    for key in (
        "ball",
        "ball_best_per_image",
        "ball_unseen",
        "ball_labelled_images",
        "ball_lower",
        "robots",
        "corners",
        "corners_inner",
        "posts",
        "field_boundary",
    ):
        r = results.get(key)
        if not isinstance(r, dict):
            continue
        cells = []
        for c in cols:
            v = r.get(c)
            cells.append("-" if v is None else (str(v) if isinstance(v, int) else f"{v:.3f}"))
        table.add_row(key, *cells)
    Console().print(table)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import progress_bar, write_json

    # Rendered frames: the realistic world unless --world clean (real images: no world).
    settings = settings_from_args(args, None if args.dataset else "realistic")
    console = Console(stderr=True)
    if args.dataset:
        from goalie.bench.vision_dataset import evaluate_dataset

        d = Path(args.dataset)
        if not d.is_dir():
            raise CliError(f"dataset folder {d} not found")
        results = evaluate_dataset(settings, d, args.format, console)
        title = f"goalie bench vision: {d} ({args.format})"
    else:
        from goalie.bench.vision_eval import evaluate_rendered
        from goalie.sim.session import load_world

        if args.frames < 1 or args.lower_frames < 0:
            raise CliError("--frames must be at least 1 and --lower-frames at least 0")
        load_world(settings)  # a bad world setting: one error line before any work
        with progress_bar("frames", console) as prog:
            task = prog.add_task("frames", total=args.frames + args.lower_frames)
            scores = evaluate_rendered(
                settings,
                args.frames,
                args.seed,
                progress=lambda i: prog.update(task, advance=1),
                lower_frames=args.lower_frames,
            )
        results = scores.to_json()
        results["seed"] = args.seed
        world = settings.overrides.get("sim", {}).get("world", "clean")
        results["world"] = world
        title = (
            f"goalie bench vision: {args.frames} rendered frames ({world} world), seed {args.seed}"
        )
    _print_table(title, results)
    if args.json:
        write_json(args.json, results)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("vision", parents=[common], help="vision against ground truth")
    p.add_argument("--frames", type=int, default=200, help="rendered frames")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--lower-frames", type=int, default=0, help="also lower-camera views, ball near the feet"
    )
    p.add_argument("--dataset", help="folder of labelled real images instead of rendered frames")
    p.add_argument("--format", choices=("voc", "yolo", "coco"), default="voc")
    p.add_argument("--json", help="write the figures here")
    p.set_defaults(func=run)
