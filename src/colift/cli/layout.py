"""``colift layout``: the fastest layout over free fields, written as a scenario TOML
(docs/cli.md, "Layout search")."""

from __future__ import annotations

import argparse

from ..files import atomic_write_text
from ..scenario import scenario_to_toml
from ..study.layout import LOCAL_METHODS, search_layout
from ..study.specs import parse_vary
from ._args import EXIT_OK, Output, add_scenario, interrupted_by_term, load, strategy
from .sweep import study_workers

NAME = "layout"
HELP = "search free fields for the fastest ok plan; write the best layout as TOML"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    parser.add_argument(
        "--free",
        action="append",
        required=True,
        metavar="FIELD=lo:hi",
        help="a dotted field (robots.right.base.0, robots.left.grasp.0…) and its range",
    )
    parser.add_argument(
        "--objective", choices=("T",), default="T", help="what to minimise: T, the traversal time"
    )
    parser.add_argument(
        "--strategy", type=strategy, default="optimal", help="load distribution (default optimal)"
    )
    parser.add_argument(
        "--samples", type=int, default=None, help="Sobol' points first (default 8 per field, 2^k)"
    )
    parser.add_argument(
        "--local",
        choices=LOCAL_METHODS,
        default="nelder-mead",
        help="local search (default nelder-mead: fewer plans, benchmarks/bench_layout.py)",
    )
    parser.add_argument(
        "--starts", type=int, default=3, help="local searches, from the best samples"
    )
    parser.add_argument("--seed", type=int, default=0, help="scrambling seed of the samples (0)")
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local Dask worker processes (default: this machine's cores); 0 without Dask",
    )
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing cluster")
    parser.add_argument("--out", required=True, help="the best layout as a scenario TOML")


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out"),)


def run(args: argparse.Namespace) -> int:
    sc = load(args)
    workers = study_workers(args)
    if args.starts < 1:
        from ..errors import ColiftError

        raise ColiftError(f"--starts: expected 1 or more, got {args.starts}")
    axes = [parse_vary(f, "--free") for f in args.free]
    with interrupted_by_term():
        res = search_layout(
            sc,
            axes,
            args.strategy,
            samples=args.samples,
            method=args.local,
            starts=args.starts,
            workers=workers,
            scheduler=args.scheduler,
            seed=args.seed,
        )
    print(
        f"colift layout: scenario {sc.name!r}, strategy {args.strategy}, "
        f"{len(res.fields)} free fields"
    )
    if res.given_time is None:
        vs = f"the scenario as given is {res.given_status}"
    else:
        imp = res.improvement or 0.0
        vs = f"{100 * imp:.2f} % faster than the scenario as given ({res.given_time:.6g} s)"
    print(f"best layout: T = {res.traversal_time:.6g} s, {vs}")
    width = max(len(f) for f in res.fields)
    for f, v, g in zip(res.fields, res.values, res.given_values, strict=True):
        print(f"  {f:<{width}} = {v:.6g}  (given {g:.6g})")
    print(
        f"plans: {res.sampled} sampled ({res.sampled_ok} ok, best {res.sampled_best:.6g} s), "
        f"{res.local_plans} in the local search ({res.method} from {res.starts} starts)"
    )
    atomic_write_text(args.out, scenario_to_toml(res.scenario), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK
