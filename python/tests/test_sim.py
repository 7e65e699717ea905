"""terrasim from Python against terrasim itself: the command line's outputs,
a run's own bits after a restore, and the errors a bad input raises."""

import _thread
import json
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import terrasim

REPO = pathlib.Path(__file__).resolve().parents[2]
WALL = ("wall_s", "realtime_factor", "mcap_bytes")


def cli():
    """The `terrasim` binary: $TERRASIM_BIN, else the tree's debug build (the
    one `cargo test` leaves), else built now."""
    exe = os.environ.get("TERRASIM_BIN") or str(REPO / "target/debug/terrasim")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--locked", "--quiet"], cwd=REPO, check=True)
    return exe


def comparable(summary):
    return {k: v for k, v in summary.items() if k not in WALL}


@pytest.mark.parametrize(
    "name, overrides",
    [
        ("straight_dry", []),  # hard ground
        ("ruts_4wd", []),  # soil that keeps its ruts
        ("fig10_on_ekbf", ["duration=6.0"]),  # formation on EKBF estimates
    ],
)
def test_run_writes_what_terrasim_run_writes(tmp_path, name, overrides):
    scenario = REPO / "scenarios" / f"{name}.toml"
    args = [cli(), "run", str(scenario), "--out", str(tmp_path / "cli")]
    for o in overrides:
        args += ["--set", o]
    subprocess.run(args, check=True, capture_output=True, env={**os.environ, "RUST_BACKTRACE": "0"})
    got = terrasim.Sim(scenario, set=overrides).run(out=tmp_path / "py")
    written = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert comparable(got) == comparable(written)
    assert comparable(json.loads((tmp_path / "py" / "summary.json").read_text())) == comparable(written)
    a = (tmp_path / "cli" / "run.mcap").read_bytes()
    b = (tmp_path / "py" / "run.mcap").read_bytes()
    assert len(a) > 1000 and a == b


def test_a_restored_snapshot_continues_bit_for_bit():
    sim = terrasim.Sim(REPO / "scenarios/bumps_4wd.toml", set={"duration": 3.0})
    sim.step(800)
    snap = sim.snapshot()
    sim.step(700)
    first = sim.state(), sim.wheels(0)
    sim.restore(snap)
    assert sim.tick == 800
    sim.step(700)
    second = sim.state(), sim.wheels("r0")
    for a, b in zip(first, second):
        for k in a:
            if k != "names":
                assert np.array_equal(a[k], b[k]), k
    assert first[0]["position"][0, 0] != 0.0


def test_state_and_wheels_have_the_documented_shapes():
    sim = terrasim.Sim(REPO / "scenarios/fig10_on_ekbf.toml", set=["duration=1.0"])
    assert sim.robots == ["left", "centre", "right"] and sim.dt == 0.001
    sim.step(100)
    assert abs(sim.time - 0.1) < 1e-12
    s = sim.state()
    assert s["position"].shape == (3, 3) and s["velocity"].shape == (3, 3)
    assert s["yaw_rate"].shape == (3, 1) and s["pivot"].shape == (3, 1)
    assert all(a.dtype == np.float64 for a in s.values())
    w = sim.wheels("centre")
    assert len(w["names"]) == 4 and w["fz"].shape == (4,)
    sim.step(900)
    # The ground carries the 10 kg robot (98.1 N) once it has settled.
    fz = sim.wheels("centre")["fz"]
    assert np.all(fz > 0.0) and abs(fz.sum() - 98.1) < 0.1 * 98.1, fz
    # Copies: writing into them changes nothing.
    s["position"][:] = 0.0
    assert np.any(sim.state()["position"] != 0.0)


def test_set_takes_python_values_as_toml():
    # A bool is TOML's, a str a bare word, a list of numbers an array.
    sim = terrasim.Sim(
        REPO / "scenarios/straight_dry.toml",
        set={"deformation.enabled": True, "surface.default": "robot_wet", "duration": 1.0},
    )
    sim.step(10)
    assert sim.wheels(0)["fz"].shape == (4,)
    assert sim.summary()["overrides"] == [
        "deformation.enabled=true",
        'surface.default="robot_wet"',
        "duration=1.0",
    ]
    # The layer is on: its figures are in the summary.
    assert sim.summary()["ruts"] is not None
    assert sim.wheels(0)["fz"].sum() > 0.0


def test_torques_from_python_drive_the_robot():
    sim = terrasim.Sim(REPO / "scenarios/straight_dry.toml", set={"duration": 3.0})
    sim.step(1000)
    sim.set_torques(0, [-1.0])
    sim.step(500)
    assert np.all(sim.wheels(0)["torque"] < 0.0)


def test_bad_inputs_raise_terrasim_exceptions():
    with pytest.raises(terrasim.ScenarioError) as e:
        terrasim.Sim(REPO / "scenarios/no_such.toml")
    assert e.value.file == str(REPO / "scenarios/no_such.toml") and e.value.field is None
    with pytest.raises(terrasim.ScenarioError, match="dt") as e:
        terrasim.Sim(REPO / "scenarios/straight_dry.toml", set={"dt": -1.0})
    assert e.value.file == str(REPO / "scenarios/straight_dry.toml") and e.value.field == "dt"
    with pytest.raises(terrasim.ScenarioError) as e:
        terrasim.Sim(REPO / "scenarios/straight_dry.toml", set=["robot[0].drive.torque=[1.0, 1.0]"])
    assert e.value.field == "robot[0].drive.torque", e.value
    sim = terrasim.Sim(REPO / "scenarios/straight_dry.toml", set={"duration": 1.0})
    with pytest.raises(terrasim.CommandError, match="set_torques"):
        sim.set_torques(0, [1.0, 1.0, 1.0])
    with pytest.raises(terrasim.CommandError):
        sim.wheels("nobody")
    other = terrasim.Sim(REPO / "scenarios/straight_dry.toml")
    with pytest.raises(terrasim.CommandError):
        sim.restore(other.snapshot())
    terrasim.check(REPO / "robot.urdf")


def test_a_bad_urdf_is_a_urdf_error_naming_its_file(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(terrasim.UrdfError) as e:
        terrasim.check(bad)
    assert e.value.file == str(bad)
    assert issubclass(terrasim.UrdfError, terrasim.TerrasimError)


def test_ctrl_c_stops_a_long_step():
    # A robot at rest (no torque), so the run is long in simulated time.
    at_rest = {"duration": 1000.0, "robot[0].drive.torque": 0.0}
    sim = terrasim.Sim(REPO / "scenarios/straight_dry.toml", set=at_rest)
    threading.Timer(0.3, _thread.interrupt_main).start()
    with pytest.raises(KeyboardInterrupt):
        sim.step(1_000_000)
    assert 0.0 < sim.time < 1000.0


def test_the_example_of_docs_python_md_runs(tmp_path, monkeypatch):
    text = (REPO / "docs/python.md").read_text()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(REPO)
    exec(compile(code.replace('"out/py"', repr(str(tmp_path / "py"))), "docs/python.md", "exec"), {})
    assert (tmp_path / "py" / "run.mcap").stat().st_size > 1000
