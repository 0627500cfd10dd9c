import subprocess
import sys

import mujoco
from conftest import cli_ok, run_cli

from continuum_mj.assets_io import assets_dir, default_mjcf_path, export_mjcf


def test_shipped_mjcf_equals_regenerated():
    assert default_mjcf_path().read_text() == export_mjcf()


def test_shipped_mjcf_loads_in_mujoco():
    model = mujoco.MjModel.from_xml_path(str(default_mjcf_path()))
    assert model.nu == 3 and model.ntendon == 3 and model.nq == 33


def test_shipped_spatial_mjcf_equals_regenerated_and_loads():
    from continuum_mj import RobotSpec

    assert default_mjcf_path(spatial=True).read_text() == export_mjcf(robot=RobotSpec(spatial=True))
    model = mujoco.MjModel.from_xml_path(str(default_mjcf_path(spatial=True)))
    assert model.nu == 6 and model.ntendon == 6 and model.nq == 99  # 3 x 11 hinge points, 3 hinges each ("symmetric")


def test_assets_resolved_from_the_package_not_the_cwd(tmp_path):
    code = "from continuum_mj.assets_io import default_mjcf_path; print(default_mjcf_path().is_file())"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
    assert (assets_dir() / "README.md").is_file()


def test_cli_info_lists_env_ids():
    stdout = cli_ok("info")
    assert "ContinuumReach-v0" in stdout and "mujoco 4." in stdout


def test_cli_export_mjcf(tmp_path):
    target = tmp_path / "model.xml"
    cli_ok("export-mjcf", "--out", target, "--links", "4")
    model = mujoco.MjModel.from_xml_path(str(target))
    assert model.nq == 3 * 5


def test_cli_bad_input_is_one_clear_line(tmp_path):
    out = run_cli(["export-mjcf", "--out", tmp_path / "m.xml", "--links", "99"])
    assert out.returncode == 2
    assert "links_per_section" in out.stderr and "Traceback" not in out.stderr


def test_cli_export_mjcf_writes_into_the_current_folder_never_the_package(tmp_path):
    before = default_mjcf_path().read_text()
    cli_ok("export-mjcf", "--links", "4", cwd=tmp_path)
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "continuum_planar_3x10.xml")).nq == 3 * 5
    assert default_mjcf_path().read_text() == before
    again = run_cli(["export-mjcf"], cwd=tmp_path)
    assert again.returncode == 2 and "exists and differs" in again.stderr  # the 4-link file is kept
    forced = run_cli(["export-mjcf", "--force"], cwd=tmp_path)
    assert forced.returncode == 0 and (tmp_path / "continuum_planar_3x10.xml").read_text() == before


def test_cli_figures_of_a_shipped_policy_go_under_results(tmp_path):
    cli_ok("figures", "shipped:ppo_fast", cwd=tmp_path)
    for name in ("training_curve.png", "task_space.png", "policies.json"):
        assert (tmp_path / "results" / "ppo_fast" / "figures" / name).stat().st_size > 0
