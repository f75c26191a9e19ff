#!/usr/bin/env python3
"""A deep comp of a whole shot as an OpenCue job, built with PyOutline (`opencue-pyoutline`):
one layer over the shot's frames in chunks, each frame of the layer one `deepcut` shot command
over its chunk (`--frames #FRAMESPEC#`, which OpenCue replaces with the chunk's frames, such as
`1001-1010`).

    python3 farm/opencue_deep_comp.py --inputs /shots/sh010/beauty.%04d.exr /shots/sh010/fx.%04d.exr \\
        --output /shots/sh010/comp.%04d.exr --flat /shots/sh010/comp-flat.%04d.exr \\
        --frames 1001-1240 --chunk 10 --threads 8 --show show --shot sh010 [--serialize job.xml]

Without --serialize it launches the job on the Cuebot that opencue's configuration names.
With --serialize FILE it writes the job spec (the XML Cuebot receives) to FILE instead and
needs no Cuebot: python/tests/test_farm.py checks that spec and runs its layer's command over
every chunk. The command is given to Cuebot as it is (no pycuerun wrapper), so the worker needs
only deepcut. PyOutline's local backend needs wrapper scripts its pip package does not install;
it is not used here.

A task's exit status is deepcut's: 0 when every frame of the chunk was written or skipped;
OpenCue retries a failed one (--retries), and with --skip-existing the retry does only the
frames still missing; a killed task leaves no partial frame.
"""

import argparse
import getpass
import shlex
import sys


def build(a):
    """The outline of the job: one Shell layer with the shot's range and chunk."""
    import outline
    from outline.modules.shell import Shell

    command = [a.deepcut, a.operation, *a.inputs, "-o", a.output]
    if a.flat:
        command += ["--flat", a.flat]
    command += [*a.extra, "--frames", "#FRAMESPEC#", "--skip-existing", "--threads", str(a.threads)]
    # Cuebot runs the command line through a shell: each word quoted.
    ol = outline.Outline(a.name or f"{a.shot}-deep-{a.operation}", shot=a.shot, show=a.show, user=a.user)
    cores = {"threads": a.threads} if a.threads > 0 else {}
    ol.add_layer(Shell(a.layer, command=[shlex.quote(w) for w in command], range=a.frames,
                       chunk=a.chunk, **cores))
    return ol


def launcher(ol, a):
    """The launcher of the job: its retries per frame."""
    import outline.cuerun

    return outline.cuerun.OutlineLauncher(ol, maxretries=a.retries)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--inputs", nargs="+", required=True, help="input frame patterns")
    p.add_argument("--output", required=True, help="the output frame pattern")
    p.add_argument("--flat", help="for merge, also the flattened result under this pattern")
    p.add_argument("--operation", default="merge", choices=["merge", "flatten", "tidy", "compress"])
    p.add_argument("--frames", required=True, help="the shot's frames (1001-1240)")
    p.add_argument("--chunk", type=int, default=10, help="frames per task")
    p.add_argument("--threads", type=int, default=0, help="threads per task (0: every core)")
    p.add_argument("--retries", type=int, default=3)
    p.add_argument("--extra", nargs=argparse.REMAINDER, default=[],
                   help="more deepcut options for every task, last on the line")
    p.add_argument("--deepcut", default="deepcut", help="the deepcut command on the workers")
    p.add_argument("--show", default="testing")
    p.add_argument("--shot", default="sh010")
    p.add_argument("--user", default=getpass.getuser())
    p.add_argument("--name", help="the job's name (default SHOT-deep-OPERATION)")
    p.add_argument("--layer", default="comp")
    p.add_argument("--serialize", metavar="FILE", help="write the job spec here instead of launching")
    a = p.parse_args(argv)
    ol = build(a)
    if a.serialize:
        import outline.backend.cue

        # The job spec Cuebot would receive, the layer's command as it is (no pycuerun).
        spec = outline.backend.cue.serialize_simple(launcher(ol, a))
        with open(a.serialize, "w", encoding="utf-8") as f:
            f.write(spec)
        print(f"wrote the job spec of {ol.get_name()} to {a.serialize}")
        return 0
    launcher(ol, a).launch(use_pycuerun=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
