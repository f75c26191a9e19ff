"""The conformance kit: the vectors against their schema, the runner on deepcut (every case
within its bound), on OpenImageIO and on programs speaking the protocol (their failures
reported, not failing this suite)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from deepcut import conformance
from deepcut.conformance import impls
from deepcut.conformance.__main__ import main

ROOT = Path(__file__).resolve().parents[2]
VECTORS = ROOT / "tests" / "vectors"
OVER = ROOT / "python" / "examples" / "over_adaptor.py"


def validate(value, schema, root, where="$"):
    """The part of JSON Schema the vectors' schema uses; returns the first violation or None."""
    if "$ref" in schema:
        schema = root["$defs"][schema["$ref"].rsplit("/", 1)[-1]]
    kinds = {"object": dict, "array": list, "string": str, "number": (int, float)}
    if "type" in schema and not isinstance(value, kinds[schema["type"]]):
        return f"{where}: not a {schema['type']}"
    if "const" in schema and value != schema["const"]:
        return f"{where}: not {schema['const']!r}"
    if "enum" in schema and value not in schema["enum"]:
        return f"{where}: {value!r} not one of {schema['enum']}"
    if "pattern" in schema and not re.search(schema["pattern"], value):
        return f"{where}: {value!r} does not match {schema['pattern']}"
    if "minLength" in schema and len(value) < schema["minLength"]:
        return f"{where}: too short"
    if "minimum" in schema and value < schema["minimum"]:
        return f"{where}: below {schema['minimum']}"
    if isinstance(value, dict):
        for key in schema.get("required", []):
            if key not in value:
                return f"{where}: missing {key}"
        if len(value) < schema.get("minProperties", 0):
            return f"{where}: too few properties"
        props = schema.get("properties", {})
        for key, v in value.items():
            sub = props.get(key, schema.get("additionalProperties", True))
            if sub is False:
                return f"{where}: unexpected {key}"
            if isinstance(sub, dict):
                bad = validate(v, sub, root, f"{where}.{key}")
                if bad:
                    return bad
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0):
            return f"{where}: too few items"
        if schema.get("uniqueItems") and len(set(map(json.dumps, value))) != len(value):
            return f"{where}: repeated items"
        for i, v in enumerate(value):
            bad = validate(v, schema.get("items", {}), root, f"{where}[{i}]")
            if bad:
                return bad
    return None


def test_the_vectors_follow_their_schema():
    schema = json.loads((VECTORS / "conformance.schema.json").read_text())
    doc = json.loads((VECTORS / "conformance.json").read_text())
    assert validate(doc, schema, schema) is None
    # the check sees what the schema forbids
    case = doc["cases"][0]
    for broken in (
        dict(case, model="cubic"),
        dict(case, bound={"relative": 1e-12}),
        dict(case, expected={"R": 0.5}),
        dict(case, surprise=1),
    ):
        assert validate(dict(doc, cases=[broken]), schema, schema) is not None


def run(tmp_path, *args):
    out = tmp_path / "rows.json"
    status = main([*args, "--json", str(out)])
    rows = {r["case"]: r for r in json.loads(out.read_text())["rows"]}
    return status, rows


def results(rows, impl):
    return {name: r["results"][impl] for name, r in rows.items()}


def test_runner_passes_for_deepcut(tmp_path, capsys):
    status, rows = run(tmp_path)
    printed = capsys.readouterr().out
    assert status == 0
    assert len(rows) == len(conformance.load()) == 136
    assert all(r["deepcut_within"] for r in rows.values())
    assert "| case | model/coincidence | inputs | deepcut rel (f64) | deepcut abs (f32) | deepcut verdict | notes |" in printed
    assert "deepcut: 136/136 within their bound" in printed


def test_runner_selects_cases(tmp_path):
    status, rows = run(tmp_path, "--cases", "seed_three_layer")
    assert status == 0 and set(rows) == {"seed_three_layer_holdout_first", "seed_three_layer_surface_first"}
    assert main(["--cases", "no_such_case"]) == 2


def test_runner_reports_openimageio_failures(tmp_path, capsys):
    pytest.importorskip("OpenImageIO", reason="the OpenImageIO adaptor needs its Python module")
    status, rows = run(tmp_path, "--impl", "openimageio")
    printed = capsys.readouterr().out
    assert status == 1  # outside some bounds: reported, and the run itself worked
    assert all(r["deepcut_within"] for r in rows.values())
    rows = results(rows, "openimageio")
    assert rows["single_point"]["within"] is True
    # deep_holdout truncates at opaque holdout samples only: the half-transparent holdout in
    # front is ignored, so OpenImageIO shows both surfaces uncut, A = .5 + .25 = .75, where
    # the cutout is .375 (seed §3.3): an error of .375, exact in f32.
    seed = rows["seed_three_layer_holdout_first"]
    assert seed["within"] is False and seed["error"] == 0.375
    assert "OpenImageIO abs | OpenImageIO verdict | OpenImageIO op |" in printed


def test_runner_through_a_command(tmp_path):
    command = f"{sys.executable} {OVER}"
    status, rows = run(tmp_path, "--impl", command, "--cases", "*point*")
    assert status == 1
    rows = results(rows, command)
    assert rows["single_point"]["within"] is True
    # The adaptor takes a volume for a point at its front: a point at the front of an opaque
    # volume then coincides with it and goes over it whole, where the exact answer shares
    # the depth between the two.
    assert rows["point_at_front_of_opaque_volume_exp"]["within"] is False
    declined = [r for r in rows.values() if r["ran"] is False]
    assert declined and all("n/a" in r["note"] for r in declined)


def test_runner_survives_a_broken_command(tmp_path, capsys):
    script = tmp_path / "broken.py"
    script.write_text("import sys\nsys.stderr.write('no idea\\n')\nsys.exit(3)\n")
    status, rows = run(tmp_path, "--impl", f"{sys.executable} {script}", "--cases", "single_point")
    assert status == 2  # wrong on single_point: the adaptor is broken
    assert "exit status 3: no idea" in rows["single_point"]["notes"][0]
    assert main(["--impl", "/no/such/program", "--cases", "single_point"]) == 2


def test_openexr_runs_through_its_adaptor_or_says_why(tmp_path, capsys):
    if impls.openexr_adaptor() is None:
        assert main(["--impl", "openexr", "--cases", "single_point"]) == 2
        assert "CompositeDeepScanLine" in capsys.readouterr().err
        return
    status, rows = run(tmp_path, "--impl", "openexr")
    assert status == 1
    rows = results(rows, "openexr")
    assert rows["single_point"]["within"] is True
    assert rows["seed_three_layer_holdout_first"]["ran"] is False  # no holdouts in OpenEXR


def test_several_implementations_side_by_side(tmp_path, capsys):
    pytest.importorskip("OpenImageIO", reason="the OpenImageIO adaptor needs its Python module")
    command = f"{sys.executable} {OVER}"
    status, rows = run(tmp_path, "--impl", "openimageio", "--impl", command, "--label", "OIIO", "--label", "over",
                       "--cases", "single_point")
    printed = capsys.readouterr().out
    assert status == 0
    assert "| OIIO abs | OIIO verdict | OIIO op | over abs | over verdict | notes |" in printed
    assert rows["single_point"]["results"][command]["within"] is True


def test_the_package_imports_without_openimageio(tmp_path):
    # OpenImageIO blocked from import: deepcut works, its bridge says why not, the runner too
    code = (
        "import sys; sys.modules['OpenImageIO'] = None\n"
        "import deepcut, deepcut.oiio\n"
        "assert not deepcut.oiio.available()\n"
        "from deepcut.conformance.__main__ import main\n"
        "sys.exit(main(['--impl', 'openimageio', '--cases', 'single_point']))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "python3-openimageio" in done.stderr
