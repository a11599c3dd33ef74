"""Bad input: every user error exits non-zero with one short message on stderr that names the
case-file field (``bodies[0].mass``), the value and what was expected; no traceback, and no
results file (nor a temporary file) left behind."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import flotilla
from flotilla.cli import main

EXAMPLES = Path(flotilla.__file__).resolve().parent / "examples"
DATABASE = EXAMPLES / "data" / "cuboid_single.nc"
TC1 = (EXAMPLES / "tc1.yaml").read_text()


def quick_case_text(database: Path = DATABASE) -> str:
    """tc1 with an absolute database path and a 20 s simulation (output every 0.5 s); a 30 s
    radiation cut-off keeps compiling the model (kernels) at a fraction of a second."""
    text = TC1.replace("database: data/cuboid_single.nc",
                       f"database: {database}\n  radiation_cutoff_time: 30.0")
    text, n = re.subn(r"(?m)^simulation: \{.*\}$",
                      "simulation: {duration: 20.0, output_interval: 0.5, ramp_duration: 5.0, "
                      "integrator: rkv65, rtol: 1.0e-6, atol: 1.0e-8}", text)
    assert n == 1 and str(database) in text
    return text


def edited(old: str, new: str, text: str | None = None, count: int = 1) -> str:
    text = quick_case_text() if text is None else text
    assert old in text, f"{old!r} not in the case text"
    return text.replace(old, new, count)


def leftovers(directory: Path, output: Path) -> list[Path]:
    """The results file and any temporary file of the atomic write."""
    return [p for p in directory.iterdir() if p.name == output.name or p.name.startswith(f".{output.name}.")]


def assert_user_error(rc, err: str, *fragments: str, directory: Path | None = None,
                      output: Path | None = None) -> str:
    assert rc not in (0, None), f"exit code {rc!r}, stderr:\n{err}"
    assert "Traceback" not in err, err
    assert "flotilla: error: " in err, err
    message = err[err.index("flotilla: error: "):]
    assert len(message) < 800 and len(message.strip().splitlines()) <= 6, f"message too long:\n{message}"
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in:\n{message}"
    if output is not None:
        assert not output.exists(), f"{output} was written despite the error"
        assert not leftovers(directory or output.parent, output)
    return message


def run_case(tmp_path: Path, text: str, capsys, command: str = "run") -> tuple[int, str, Path]:
    case = tmp_path / "case.yaml"
    case.write_text(text)
    output = tmp_path / "out.nc"
    capsys.readouterr()
    rc = main([command, str(case), "-o", str(output), "--quiet"])
    return rc, capsys.readouterr().err, output


@pytest.fixture(scope="module")
def single_direction_database(tmp_path_factory) -> Path:
    """The cuboid database reduced to one wave direction (180 deg): no periodic closure."""
    from flotilla.hydro import load_database, write_database
    db = load_database(DATABASE)
    k = int(np.argmin(np.abs(np.angle(np.exp(1j * (db.directions - np.pi))))))
    assert np.isclose(np.degrees(db.directions[k]), 180.0)
    one = dataclasses.replace(db, directions=db.directions[[k]], excitation=db.excitation[:, [k], :])
    path = tmp_path_factory.mktemp("hydro") / "cuboid_one_direction.nc"
    write_database(one, path)
    return path


# -- case-file errors, each naming field, value and expectation ---------------------------------
HAWSER = "  - {{type: hawser, name: h1, body: cuboid, point: [22.5, 0, 1.4], anchor: [60, 0, 1.4], " \
         "tension_curve: {curve}{extra}}}\n"
FENDER = "  - {{type: fender, name: f1, body: cuboid, point: [22.5, 0, 0], plane_point: [25, 0, 0], " \
         "plane_normal: [-1, 0, 0], height: 2.0, force_curve: {curve}{extra}}}\n"


def with_connection(line: str) -> str:
    """The quick case with ``line`` as its first connection."""
    text = quick_case_text()
    at = text.index("\n", text.index("\nconnections:") + 1) + 1
    return text[:at] + line + text[at:]


CASE_ERRORS = {
    "missing mass": (lambda: re.sub(r"(?m)^    mass: .*\n", "", quick_case_text()),
                     ["bodies[0].mass", "required key is missing"]),
    "negative mass": (lambda: edited("mass: 18.19e6", "mass: -18.19e6"),
                      ["bodies[0].mass", "-18190000", "greater than 0"]),
    "negative draft": (lambda: edited("draft: 8.96", "draft: -8.96"),
                       ["bodies[0].geometry.box.draft", "-8.96", "greater than 0"]),
    "frequency outside database": (lambda: edited("frequency: 0.415", "frequency: 5.0"),
                                   ["waves.frequency", "5 rad/s", "0.05", "2.5 rad/s"]),
    "unknown body in connection": (lambda: edited("name: spring2, body: cuboid", "name: spring2, body: cubiod"),
                                   ["connections[1].body", "'cubiod'", "'cuboid'"]),
    "missing database": (lambda: edited(str(DATABASE), "/nonexistent/folder/hydro.nc"),
                         ["hydrodynamics.database", "/nonexistent/folder/hydro.nc", "does not exist"]),
    "negative duration": (lambda: edited("duration: 20.0", "duration: -20.0"),
                          ["simulation.duration", "-20", "greater than 0"]),
    "unknown key": (lambda: edited("mass: 18.19e6", "mas: 18.19e6"),
                    ["bodies[0].mas", "unknown key", "'mass'"]),
    "frequency and period": (lambda: edited("frequency: 0.415", "frequency: 0.415, period: 15.0"),
                             ["waves", "'frequency'", "'period'", "0.415", "15.0"]),
    "rk4 without time_step": (lambda: edited("integrator: rkv65", "integrator: rk4"),
                              ["simulation", "'rk4'", "'time_step'"]),
    "pretension too large": (lambda: edited("stiffness: 64263.5, pretension: 1286250.0",
                                            "stiffness: 6426.35, pretension: 1286250.0"),
                             ["connections[0].pretension", "1286250", "longer than the spring"]),
    "missing hydrodynamics with a wet body": (
        lambda: re.sub(r"(?m)^hydrodynamics:\n(?:  .*\n)+", "", quick_case_text()),
        ["hydrodynamics", "is missing", "'cuboid'", "dry"]),
    "negative stiffness": (lambda: edited("stiffness: 64263.5", "stiffness: -64263.5"),
                           ["connections[0].stiffness", "-64263.5", "greater than 0"]),
    "unknown wave type": (lambda: edited("type: regular", "type: regulr"),
                          ["waves.type", "'regulr'", "'regular'"]),
    "water depth differs from the database": (lambda: edited("water_depth: 175.0", "water_depth: 100.0"),
                                              ["environment.water_depth", "100", "175"]),
    "hawser table not monotonic": (lambda: with_connection(HAWSER.format(curve="{elongation: [0, 1, 2], "
                                                                         "tension: [0, 5.0e5, 3.0e5]}", extra="")),
                                   ["connections[0].tension_curve", "tension[2] = 300000", "tension[1] = 500000",
                                    "must not decrease"]),
    "hawser elongation not increasing": (lambda: with_connection(HAWSER.format(
        curve="{strain_percent: [0, 4, 2], tension: [0, 1.0e5, 2.0e5]}", extra="")),
        ["connections[0].tension_curve", "strain_percent[2] = 2", "strictly increasing"]),
    "fender with a negative stiffness": (lambda: with_connection(FENDER.format(
        curve="{polynomial: [-1.0e6], of: deflection}", extra="")),
        ["connections[0].force_curve", "c_1 = -1e+06", "negative", "non-decreasing"]),
    "fender plane on an unknown body": (lambda: with_connection(FENDER.format(
        curve="{deflection: [0, 1], force: [0, 1.0e6]}", extra=", plane_body: quay")),
        ["connections[0].plane_body", "'quay'", "'cuboid'"]),
    "hawser to an unknown body": (lambda: with_connection(HAWSER.format(
        curve="{elongation: [0, 1], tension: [0, 1.0e6]}", extra="").replace("anchor: [60, 0, 1.4]",
                                                                              "to_body: tug, to_point: [60, 0, 1.4]")),
        ["connections[0].to_body", "'tug'", "'cuboid'"]),
    "hawser pretension above its breaking load": (lambda: with_connection(HAWSER.format(
        curve="{elongation: [0, 1], tension: [0, 1.0e6]}", extra=", pretension: 2.0e5, breaking_load: 1.0e5")),
        ["connections[0].pretension", "200000 N", "breaking load 100000 N"]),
    "catenary longer than a line with no seabed can be": (lambda: with_connection(
        "  - {type: catenary, name: c1, body: cuboid, fairlead: [22.5, 22.5, -5.0], anchor: [450.0, 450.0, -175.0], "
        "length: 900.0, weight: 1060.0, stiffness: 6.0e8, seabed_contact: false}\n"),
        ["connections[0].length", "213.35 m below the seabed", "seabed_contact: true"]),
    "MoorDyn input file that does not exist": (lambda: quick_case_text() + "moordyn: {input_file: /nonexistent/mooring.dat}\n",
                                               ["moordyn.input_file", "/nonexistent/mooring.dat", "does not exist"]),
    "hawser with a negative damping": (lambda: with_connection(HAWSER.format(
        curve="{elongation: [0, 1], tension: [0, 1.0e6]}", extra=", damping: -5.0")),
        ["connections[0].damping", "-5.0", "greater than or equal to 0"]),
}


@pytest.mark.parametrize("name", list(CASE_ERRORS))
def test_case_error_is_reported_without_traceback_or_output(name, tmp_path, capsys):
    make_text, fragments = CASE_ERRORS[name]
    rc, err, output = run_case(tmp_path, make_text(), capsys)
    assert rc == 1
    assert_user_error(rc, err, *fragments, output=output)


def test_wave_direction_outside_database(tmp_path, capsys, single_direction_database):
    text = edited("direction: 180.0}", "direction: 90.0}", quick_case_text(single_direction_database))
    rc, err, output = run_case(tmp_path, text, capsys)
    assert_user_error(rc, err, "waves.direction", "90 deg", "[180] deg", output=output)


def test_wave_direction_inside_single_direction_database_runs(tmp_path, capsys, single_direction_database):
    """Control for the test above: the same database accepts its own direction."""
    from flotilla.case import load_case
    from flotilla.model.compile import compile_case
    case = tmp_path / "case.yaml"
    case.write_text(quick_case_text(single_direction_database))
    model = compile_case(load_case(case), progress=False)
    assert np.allclose(model.waves.direction, np.pi)


def test_yaml_syntax_error_reports_line_and_column(tmp_path, capsys):
    text = edited("mass: 18.19e6", "mass: [18.19e6")
    mass_line = next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith("    mass: ["))
    rc, err, output = run_case(tmp_path, text, capsys)
    message = assert_user_error(rc, err, "YAML syntax error", str(tmp_path / "case.yaml"), output=output)
    where = re.search(r"line (\d+), column (\d+)", message)
    assert where, message
    assert int(where.group(1)) in (mass_line, mass_line + 1)


def test_yaml_tab_indentation(tmp_path, capsys):
    text = edited("    mass: 18.19e6", "\tmass: 18.19e6")
    rc, err, output = run_case(tmp_path, text, capsys)
    message = assert_user_error(rc, err, "YAML syntax error", output=output)
    assert re.search(r"line \d+, column \d+", message)


def test_case_file_that_is_not_a_mapping(tmp_path, capsys):
    rc, err, output = run_case(tmp_path, "- just\n- a list\n", capsys)
    assert_user_error(rc, err, "mapping", "list", output=output)


def test_missing_case_file(tmp_path, capsys):
    output = tmp_path / "out.nc"
    rc = main(["run", str(tmp_path / "nothere.yaml"), "-o", str(output), "--quiet"])
    assert_user_error(rc, capsys.readouterr().err, "nothere.yaml", "does not exist", output=output)


def test_errors_are_reported_by_rao_too(tmp_path, capsys):
    rc, err, output = run_case(tmp_path, edited("mass: 18.19e6", "mass: -18.19e6"), capsys, command="rao")
    assert_user_error(rc, err, "bodies[0].mass", output=output)


# -- command-line errors ------------------------------------------------------------------------
def test_run_without_case_or_example(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main(["run", "--quiet"])
    assert_user_error(rc, capsys.readouterr().err, "case file", "--example")
    assert list(tmp_path.iterdir()) == []


def test_unknown_example(tmp_path, capsys):
    output = tmp_path / "out.nc"
    rc = main(["run", "--example", "tc99", "--quiet", "-o", str(output)])
    assert_user_error(rc, capsys.readouterr().err, "'tc99'", "tc1", "tc6", output=output)


def test_stats_on_missing_file(tmp_path, capsys):
    rc = main(["stats", str(tmp_path / "missing.nc")])
    assert_user_error(rc, capsys.readouterr().err, "missing.nc", "does not exist")


def test_plot_on_missing_file(tmp_path, capsys):
    output = tmp_path / "p.png"
    rc = main(["plot", str(tmp_path / "missing.nc"), "-o", str(output)])
    assert_user_error(rc, capsys.readouterr().err, "missing.nc", "does not exist", output=output)


def test_stats_on_a_file_that_is_not_netcdf(tmp_path, capsys):
    bad = tmp_path / "bad.nc"
    bad.write_text("not a netCDF file\n")
    rc = main(["stats", str(bad)])
    assert_user_error(rc, capsys.readouterr().err, "bad.nc")


def test_stats_on_a_netcdf_that_is_not_a_results_file(capsys):
    rc = main(["stats", str(DATABASE)])
    assert_user_error(rc, capsys.readouterr().err, "cuboid_single.nc", "not a Flotilla results file")


def test_output_path_that_cannot_be_created(tmp_path, capsys):
    case = tmp_path / "case.yaml"
    case.write_text(quick_case_text())
    blocker = tmp_path / "afile"
    blocker.write_text("")
    rc = main(["rao", str(case), "-o", str(blocker / "rao.nc"), "--quiet"])
    assert_user_error(rc, capsys.readouterr().err, "afile")
    assert blocker.is_file()


@pytest.mark.parametrize("option, value, fragments", [
    ("--frequencies", "1:2", ["--frequencies", "START:STOP:COUNT", "'1:2'"]),
    ("--frequencies", "0.1:9.0:10", ["--frequencies", "9", "2.5 rad/s"]),
    ("--directions", "90,abc", ["--directions", "'90,abc'"]),
])
def test_rao_option_errors(option, value, fragments, tmp_path, capsys):
    case = tmp_path / "case.yaml"
    case.write_text(quick_case_text())
    output = tmp_path / "rao.nc"
    rc = main(["rao", str(case), option, value, "-o", str(output), "--quiet"])
    assert_user_error(rc, capsys.readouterr().err, *fragments, output=output)


def test_unknown_command_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice" in err and "Traceback" not in err


# -- the real process: exit code and stderr ---------------------------------------------------
@pytest.mark.parametrize("name", ["missing mass", "frequency outside database"])
def test_subprocess_exit_code_and_no_traceback(name, tmp_path):
    make_text, fragments = CASE_ERRORS[name]
    case = tmp_path / "case.yaml"
    case.write_text(make_text())
    output = tmp_path / "out.nc"
    done = subprocess.run([sys.executable, "-m", "flotilla.cli", "run", str(case), "-o", str(output), "--quiet"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    assert done.stdout == ""
    assert_user_error(done.returncode, done.stderr, *fragments, output=output)


def test_subprocess_stats_on_missing_file(tmp_path):
    done = subprocess.run([sys.executable, "-m", "flotilla.cli", "stats", str(tmp_path / "missing.nc")],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 1
    assert_user_error(done.returncode, done.stderr, "missing.nc", "does not exist")
