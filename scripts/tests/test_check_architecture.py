"""The architecture check on small made-up workspaces: each rule fails where it should."""

import importlib.util
import pathlib

SCRIPT = pathlib.Path(__file__).resolve().parent.parent / "check_architecture.py"
spec = importlib.util.spec_from_file_location("check_architecture", SCRIPT)
arch = importlib.util.module_from_spec(spec)
spec.loader.exec_module(arch)


def workspace(tmp_path, rows, crates):
    """rows: [(crate, layer)] in table order; crates: {crate: manifest text after [package]}."""
    table = "\n".join(f"| `{name}` | {layer} | x |" for name, layer in rows)
    (tmp_path / "ARCHITECTURE.md").write_text(f"| crate | layer | what |\n| --- | --- | --- |\n{table}\n")
    for name, body in crates.items():
        folder = tmp_path / "crates" / name
        folder.mkdir(parents=True)
        (folder / "Cargo.toml").write_text(f'[package]\nname = "{name}"\n{body}\n')
    return tmp_path


def test_the_real_workspace_passes():
    assert arch.check(arch.ROOT) == []


def test_a_dependency_on_the_same_layer_fails(tmp_path):
    root = workspace(tmp_path, [("tracksuit-a", 0), ("tracksuit-b", 0)], {
        "tracksuit-a": "", "tracksuit-b": '[dependencies]\ntracksuit-a = "1"'})
    assert arch.check(root) == ["tracksuit-b (layer 0) depends on tracksuit-a (layer 0): not a lower layer"]


def test_ort_outside_the_inference_crate_fails(tmp_path):
    root = workspace(tmp_path, [("tracksuit-infer", 1), ("tracksuit-engine", 3)], {
        "tracksuit-infer": '[dependencies]\nort = "2"',
        "tracksuit-engine": '[target.\'cfg(unix)\'.dependencies]\nort = "2"'})
    assert arch.check(root) == ["tracksuit-engine depends on ort: only tracksuit-infer may"]


def test_gui_and_live_crates_are_confined(tmp_path):
    root = workspace(tmp_path, [("tracksuit-cli", 5)], {
        "tracksuit-cli": '[dependencies]\negui = "0.37"\n[dev-dependencies]\nrosc = "0.11"'})
    assert sorted(arch.check(root)) == [
        "tracksuit-cli depends on egui: only tracksuit-viewer may",
        "tracksuit-cli depends on rosc: only tracksuit-live may",
    ]


def test_testkit_is_dev_only_and_above_its_own_dependencies(tmp_path):
    root = workspace(tmp_path, [("tracksuit-math", 0), ("tracksuit-bvh", 1), ("tracksuit-testkit", 1), ("tracksuit-io", 1)], {
        "tracksuit-math": '[dev-dependencies]\ntracksuit-testkit = "1"',
        "tracksuit-bvh": '[dev-dependencies]\ntracksuit-testkit = "1"',
        "tracksuit-io": '[dependencies]\ntracksuit-testkit = "1"',
        "tracksuit-testkit": '[dependencies]\ntracksuit-math = "1"'})
    assert sorted(arch.check(root)) == [
        "tracksuit-io depends on tracksuit-testkit: test support is a dev-dependency only",
        "tracksuit-math (layer 0) dev-depends on tracksuit-testkit, which depends on layer 0",
    ]


def test_rows_out_of_layer_order_fail(tmp_path):
    root = workspace(tmp_path, [("tracksuit-b", 1), ("tracksuit-a", 0)], {"tracksuit-a": "", "tracksuit-b": ""})
    assert arch.check(root) == ["ARCHITECTURE.md lists the crates out of layer order"]


def test_an_unlisted_crate_fails(tmp_path):
    root = workspace(tmp_path, [("tracksuit-a", 0)], {"tracksuit-a": "", "tracksuit-x": ""})
    assert arch.check(root) == ["tracksuit-x is not listed in ARCHITECTURE.md"]
