#!/usr/bin/env python3
"""Every preset on one process and under `mpirun -n N`, its run folders compared byte for byte.

    python3 scripts/presets-on-processes.py                 # every preset, N = 2 (45 min here)
    python3 scripts/presets-on-processes.py -n 3 demo notched-beam --fraction 0.1
    python3 scripts/presets-on-processes.py snap-back-beam-slender --fraction 0.9 --set \
        'platen.2.motion={ servo = { gauge = "cmod", rate = 1.5e-3, gain = 1e4, integral_time = 2e-3 } }'

The presets are the decks of `examples/` and those `ldem preset list` derives from them. A run
over several processes must write the run folder of one process (docs/validation.md §11):
history, events, sensors, model.json, the snapshots and summary.json but for its wall time,
speed, threads and processes. This runs each preset (or the first `--fraction` of its
duration) as `ldem run --threads 2` and as `mpirun -n N ldem run --threads 1`, then compares
every file the two runs wrote, and prints a line a preset: its bars, steps, the wall times, and
"same" or the files that differ. A preset whose sweep has fewer chunks than N (which ldem
refuses to spread over N processes) runs both times with `--set solver.sweep_chunks=N`, which
the line says. Needs `cargo build --release -p ldem-cli --features mpi` and Open MPI.
The exit status is 1 when a folder differs, when the two runs end with different exit statuses,
or when a preset could not be compared for another reason than a model too small to cut.
"""
import argparse
import filecmp
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LDEM = ROOT / "target" / "release" / "ldem"
# what summary.json may differ in between runs of one model
RUN_KEYS = ("wall_seconds", "bar_updates_per_second", "threads", "processes")


def deck_of(name, tmp):
    """The deck of a preset: `examples/NAME.toml`, or what `ldem preset NAME` prints (the
    presets derived from an example: `ldem preset list`), written into `tmp`."""
    deck = ROOT / "examples" / f"{name}.toml"
    if deck.is_file():
        return deck
    r = subprocess.run([str(LDEM), "preset", name], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"no preset {name}: {r.stderr.strip()}")
    deck = Path(tmp, f"{name}.toml")
    deck.write_text(r.stdout)
    return deck


def every_preset():
    """The examples and the presets of `ldem preset list`, by name."""
    r = subprocess.run([str(LDEM), "preset", "list"], capture_output=True, text=True, check=True)
    listed = {line.split()[0] for line in r.stdout.splitlines() if line.strip()}
    return sorted(listed | {p.stem for p in (ROOT / "examples").glob("*.toml")})


def duration_of(deck):
    """The deck's solver.duration (the presets give it as a number)."""
    import tomllib
    return tomllib.loads(deck.read_text())["solver"]["duration"]


def chunks_of(deck, sets, env):
    """The chunks of the deck's sweep with the overrides `sets`, from `ldem check --json`."""
    r = subprocess.run([str(LDEM), "check", str(deck), "--json", *sets], capture_output=True,
                       text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"ldem check {deck}: {r.stderr.strip()}")
    return json.loads(r.stdout)["sweep_chunks"]


def run(cmd, env):
    start = time.time()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    return r, time.time() - start


def differences(a, b):
    """The files of folders a and b that differ (summary.json but for RUN_KEYS)."""
    names = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    names |= {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    differ = []
    for n in sorted(names):
        fa, fb = a / n, b / n
        if not (fa.is_file() and fb.is_file()):
            differ.append(f"{n} (only one)")
        elif n.name == "summary.json":
            ja, jb = (json.loads(f.read_text()) for f in (fa, fb))
            for k in RUN_KEYS:
                ja.pop(k, None)
                jb.pop(k, None)
            if ja != jb:
                differ.append(str(n))
        elif not filecmp.cmp(fa, fb, shallow=False):
            differ.append(str(n))
    return differ


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("presets", nargs="*", help="preset names (default: every one)")
    ap.add_argument("-n", type=int, default=2, help="processes of the mpirun run")
    ap.add_argument("--fraction", type=float, default=1.0, help="of each preset's duration")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for both runs")
    args = ap.parse_args()
    names = [n.removesuffix(".toml") for n in args.presets] or every_preset()
    # one process: none of an MPI launcher's variables (ldem would take it for one of several)
    alone = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMI", "MPI_"))}
    env = dict(alone, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            deck = deck_of(name, tmp)
            sets = ["--set", f"solver.duration={duration_of(deck) * args.fraction!r}"]
            sets += [a for kv in args.set for a in ("--set", kv)]
            if chunks_of(deck, sets, alone) < args.n:
                sets += ["--set", f"solver.sweep_chunks={args.n}"]
                name += f" (solver.sweep_chunks={args.n})"
            common = ["run", str(deck), "--quiet", "--no-report", *sets]
            one, many = Path(tmp, deck.stem, "one"), Path(tmp, deck.stem, "many")
            r1, t1 = run([str(LDEM), *common, "--out", str(one), "--threads", "2"], alone)
            mpirun = ["mpirun", "--oversubscribe", "-n", str(args.n), str(LDEM)]
            rn, tn = run([*mpirun, *common, "--out", str(many), "--threads", "1"], env)
            if not (one / "summary.json").exists() or not (many / "summary.json").exists():
                lines = (rn.stderr if (one / "summary.json").exists() else r1.stderr).splitlines()
                why = next((x for x in lines if x.startswith("error")), "no message")
                failed |= "cannot be cut finer" not in why
                print(f"{name}: not compared: {why}", flush=True)
                continue
            s = json.loads((one / "summary.json").read_text())
            differ = differences(one, many)
            if r1.returncode != rn.returncode:
                differ.append(f"exit status {r1.returncode} against {rn.returncode}")
            failed |= bool(differ)
            verdict = "same" if not differ else "DIFFER: " + ", ".join(differ)
            print(f"{name}: {s['bars']} bars, {s['steps']} steps ({s['stopped_by']}), "
                  f"{t1:.1f} s on 1 process, {tn:.1f} s on {args.n}: {verdict}", flush=True)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
