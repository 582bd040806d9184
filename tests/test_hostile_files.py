"""Hostile and malformed mechanism files through the command line: exit 2, one line, within seconds.

Every reproducer of issue 11 runs ``python -m mobilitylab analyze FILE`` in a
subprocess with a timeout and a memory limit, and checks that standard error
holds exactly one line that names the problem.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys

import pytest

FOURBAR = {"motion": "planar", "joints": [
    {"type": "R", "bodies": ["g", "a"], "point": [0, 0]},
    {"type": "R", "bodies": ["a", "b"], "point": [1, 1]},
    {"type": "R", "bodies": ["b", "c"], "point": [2, 1]},
    {"type": "R", "bodies": ["c", "g"], "point": [3, 0]}]}
MEMORY = 1 << 30     # 1 GiB address space for the child (plenty for a small file)


def _limit_memory() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY + (512 << 20), MEMORY + (512 << 20)))


def run_cli(path: str, timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mobilitylab", "analyze", path], capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL, preexec_fn=_limit_memory)


def assert_one_line_error(proc: subprocess.CompletedProcess, *needles: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-500:], proc.stderr[-2000:])
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    assert lines[0].startswith("mobilitylab: error: ")
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert proc.stdout == ""


def fourbar_with(**changes) -> dict:
    data = json.loads(json.dumps(FOURBAR))
    for key, value in changes.items():
        data[key] = value
    return data


def _write(tmp_path, name: str, content: str | bytes) -> str:
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return str(p)


def _text(data) -> str:
    return json.dumps(data)


def _point(value) -> str:
    data = fourbar_with()
    data["joints"][3]["point"] = value
    return json.dumps(data)


CASES = {
    "integer too large for a float": ("big.json", _point([10 ** 400, 0]), ["401 digits", "out of range"]),
    "5,000-digit literal": ("digits.json", _text(FOURBAR).replace("[3, 0]", "[" + "3" * 5000 + ", 0]"),
                            ["5000 digits"]),
    "JSON nested 3,000 deep": ("deep.json", "[" * 3000 + "]" * 3000, ["nested more than"]),
    "JSON nested 100,000 deep in a key": ("deeper.json", '{"joints": ' + "[" * 100000 + "]" * 100000 + "}",
                                          ["nested more than"]),
    "YAML nested 3,000 deep": ("deep.yaml", "joints: " + "[" * 3000 + "]" * 3000 + "\n", ["nested more than"]),
    "YAML alias bomb": ("bomb.yaml", 'a: &a ["x","x","x","x","x","x","x","x","x"]\n'
                        + "".join(f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n"
                                  for p, c in zip("abcdefgh", "bcdefghi")), ["YAML aliases are not allowed"]),
    "YAML duplicate key": ("dup.yaml", "motion: planar\nmotion: spatial\njoints: []\n", ["'motion' appears twice"]),
    "YAML huge integer": ("big.yaml", "joints:\n  - {type: S, bodies: [a, b], point: [" + "9" * 5000 + ", 0, 0]}\n",
                          ["5000 digits"]),
    "twist of 1e308": ("twist.json", _text({"joints": [
        {"type": "twists", "bodies": ["g", "a"], "twists": [[1e308, 0, 0, 0, 0, 0]]},
        {"type": "S", "bodies": ["a", "g"], "point": [0, 0, 0]}]}), ["twists[0][0]", "out of range"]),
    "coordinates scaled by 1e200": ("scaled.json", _point([3e200, 0]), ["joints[3].point[0]", "out of range"]),
    "pitch of 1e10": ("pitch.json", _text({"joints": [
        {"type": "H", "bodies": ["g", "a"], "point": [0, 0, 0], "axis": [0, 0, 1], "pitch": 1e10},
        {"type": "S", "bodies": ["a", "g"], "point": [1, 0, 0]}]}), ["joints[0].pitch", "out of range"]),
    "numbers as strings": ("strings.json", _point(["3", "0"]), ["joint #4", "'point' must be a list of 2 numbers"]),
    "numbers as booleans": ("bools.json", _point([True, 0]), ["joints[3].point[0]", "true"]),
    "pitch as a string": ("pitchstr.json", _text({"joints": [
        {"type": "H", "bodies": ["g", "a"], "point": [0, 0, 0], "axis": [0, 0, 1], "pitch": "0.1"},
        {"type": "S", "bodies": ["a", "g"], "point": [1, 0, 0]}]}), ["'pitch' must be a number"]),
    "NaN": ("nan.json", _text(FOURBAR).replace("[3, 0]", "[NaN, 0]"), ["NaN is not a JSON number"]),
    "Infinity": ("inf.json", _text(FOURBAR).replace("[3, 0]", "[Infinity, 0]"), ["Infinity is not a JSON number"]),
    "duplicate keys": ("dup.json", _text(FOURBAR).replace('"motion": "planar"', '"motion": "planar", "motion": "x"'),
                       ["'motion' appears twice"]),
    "center in a planar file": ("center.json", _text(fourbar_with(center=[0, 0, 0])),
                                ["'center' applies only to spherical"]),
    "non-string description": ("desc.json", _text(fourbar_with(description=5)), ["'description' must be a string"]),
    "not UTF-8": ("latin.json", b'{"name": "\xe9", "joints": []}', ["not UTF-8"]),
    "truncated JSON": ("cut.json", _text(FOURBAR)[:40], ["malformed JSON"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_file(tmp_path, case):
    name, content, needles = CASES[case]
    assert_one_line_error(run_cli(_write(tmp_path, name, content)), *needles)


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_devices_are_not_read(device):
    if not os.path.exists(device):
        pytest.skip(f"{device} does not exist here")
    assert_one_line_error(run_cli(device, timeout=20), "not a regular file")


def test_fifo_without_writer_does_not_wait(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    assert_one_line_error(run_cli(str(fifo), timeout=20), "FIFO")


def test_directory(tmp_path):
    assert_one_line_error(run_cli(str(tmp_path)), "directory")


def test_file_over_the_size_limit(tmp_path):
    from mobilitylab.core.io import MAX_FILE_BYTES

    p = tmp_path / "huge.json"
    with open(p, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)          # sparse: no disk space used
    assert_one_line_error(run_cli(str(p)), "bytes", "limit")


def test_file_name_with_a_newline_gives_one_line(tmp_path):
    p = _write(tmp_path, "two\nlines.json", "{")
    proc = run_cli(p)
    assert_one_line_error(proc, "two\\nlines.json", "malformed JSON")


def test_missing_file_name_with_a_newline(tmp_path):
    assert_one_line_error(run_cli(str(tmp_path / "no\nsuch.json")), "no such file")


def test_body_name_with_a_newline_gives_one_line(tmp_path):
    data = fourbar_with()
    data["ground"] = "nowhere\nelse"
    assert_one_line_error(run_cli(_write(tmp_path, "ground.json", _text(data))), "'ground'")


def test_the_good_four_bar_still_passes(tmp_path):
    proc = run_cli(_write(tmp_path, "ok.json", _text(FOURBAR)))
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


# The same files in-process (``mobilitylab.cli.main``): the subprocess runs above prove the real command
# line, these let a mutation of ``mobilitylab.core.io`` be caught (a subprocess imports the unmutated copy).

def assert_one_line_error_in_process(capsys, path: str, *needles: str) -> None:
    from mobilitylab.cli import main

    status = main(["analyze", path])
    out, err = capsys.readouterr()
    assert status == 2, (status, out[-500:], err[-2000:])
    lines = err.splitlines()
    assert len(lines) == 1, err[-2000:]
    assert lines[0].startswith("mobilitylab: error: ")
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert out == ""


MODEL_ERRORS = {"numbers as strings"}


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_file_in_process(tmp_path, capsys, case):
    name, content, needles = CASES[case]
    path = _write(tmp_path, name, content)
    # the file's own limits name the file; a joint's geometry error (from the model) names the joint only
    prefix = "mobilitylab: error: " if case in MODEL_ERRORS else f"mobilitylab: error: {path}: "
    assert_one_line_error_in_process(capsys, path, prefix, *needles)


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_devices_are_not_read_in_process(capsys, device):
    if not os.path.exists(device):
        pytest.skip(f"{device} does not exist here")
    assert_one_line_error_in_process(capsys, device, f"{device}: not a regular file (a device)")


def test_fifo_and_directory_in_process(tmp_path, capsys):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    assert_one_line_error_in_process(capsys, str(fifo), "not a regular file (a FIFO (named pipe))")
    assert_one_line_error_in_process(capsys, str(tmp_path), "not a regular file (a directory)")


def test_size_limit_in_process(tmp_path, capsys):
    from mobilitylab.core.io import MAX_FILE_BYTES

    assert MAX_FILE_BYTES == 16 * 2 ** 20
    p = tmp_path / "huge.json"
    with open(p, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)
    assert_one_line_error_in_process(capsys, str(p), "the file has 16,777,217 bytes, more than the limit of "
                                                     "16,777,216")
    with open(p, "r+b") as fh:                # exactly at the limit: read, then refused as JSON (all NUL bytes)
        fh.truncate(MAX_FILE_BYTES)
    assert_one_line_error_in_process(capsys, str(p), "malformed JSON at line 1, column 1")


def test_names_with_newlines_in_process(tmp_path, capsys):
    p = _write(tmp_path, "two\nlines.json", "{")
    assert_one_line_error_in_process(capsys, p, "two\\nlines.json", "malformed JSON")
    assert_one_line_error_in_process(capsys, str(tmp_path / "no\nsuch.json"), "no\\nsuch.json: no such file")


def test_the_good_four_bar_in_process(tmp_path, capsys):
    from mobilitylab.cli import main

    assert main(["analyze", _write(tmp_path, "ok.json", _text(FOURBAR))]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.strip()
