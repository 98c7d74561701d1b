"""`make generate` is atomic: a failing or interrupted generation leaves
generated/ as it was, or complete and new; never a mix, never a stray file.

The derivation itself is replaced by a fake that writes files (the real one
takes ~20 s); what is tested is the writing and the swap.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from codegen import generate
from tests.paths import ROOT

OLD = {"whipple_toroidal.c": "previous output\n", "stale_only_in_old.h": "old\n"}


def _old_tree(tmp_path):
    target = tmp_path / "generated"
    target.mkdir()
    for name, text in OLD.items():
        (target / name).write_text(text)
    return target


def _tree(folder):
    return {p.name: p.read_text() for p in sorted(folder.iterdir())}


def _siblings(tmp_path):
    return sorted(p.name for p in tmp_path.iterdir() if p.name != "generated")


def _fake_model(name, digest, outdir):
    for suffix in (".c", ".h", "_manifest.json"):
        (outdir / f"{name}{suffix}").write_text(f"new {suffix}\n")
    return {"functions": {}}


def test_failed_generation_leaves_target_untouched(tmp_path, monkeypatch):
    target = _old_tree(tmp_path)

    def explode(name, digest, outdir):
        (outdir / f"{name}.c").write_text("half a file")  # written to scratch first
        raise RuntimeError(f"derivation of {name} failed")

    monkeypatch.setattr(generate, "generate_model", explode)
    with pytest.raises(RuntimeError, match="derivation of whipple_toroidal failed"):
        generate.generate_all(target, ["whipple_toroidal"], [])
    assert _tree(target) == OLD
    assert _siblings(tmp_path) == []  # no scratch directory, no *.tmp


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two renames"])
def test_success_replaces_the_whole_tree(tmp_path, monkeypatch, exchange):
    target = _old_tree(tmp_path)
    monkeypatch.setattr(generate, "generate_model", _fake_model)
    if not exchange:
        monkeypatch.setattr(generate, "_exchange", lambda a, b: False)
    generate.generate_all(target, ["whipple_toroidal"], [])
    tree = _tree(target)
    assert set(tree) == {"__init__.py", "whipple_toroidal.c", "whipple_toroidal.h",
                         "whipple_toroidal_manifest.json"}  # the stale file is gone
    assert tree["whipple_toroidal.c"] == "new .c\n"
    assert _siblings(tmp_path) == []
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o777 & ~umask  # as mkdir, not mkdtemp's 0700


def test_leftovers_of_a_killed_run_are_cleaned_and_the_old_tree_restored(tmp_path, monkeypatch):
    # SIGKILL between the two renames of the fallback swap: generated/ is at
    # .generated.old-<pid>, and a scratch directory is left.
    (tmp_path / ".generated.old-123").mkdir()
    (tmp_path / ".generated.old-123" / "whipple_toroidal.c").write_text("previous output\n")
    (tmp_path / ".generated.new-abc").mkdir()
    generate._clean_leftovers(tmp_path / "generated")
    assert _tree(tmp_path / "generated") == {"whipple_toroidal.c": "previous output\n"}
    assert _siblings(tmp_path) == []


CHILD = textwrap.dedent("""
    import os, sys, time
    sys.path.append({root!r})
    from codegen import generate

    def slow_model(name, digest, outdir):
        for i, suffix in enumerate((".c", ".h", "_manifest.json")):
            (outdir / (name + suffix)).write_text("new " + suffix + "\\n")
            if i == 1 and {phase!r} == "write":
                print("writing", flush=True)
                time.sleep(20)  # killed here
        return {{"functions": {{}}}}

    generate.generate_model = slow_model
    if {phase!r} == "swap":  # the fallback's two renames, with a pause between
        generate._exchange = lambda a, b: False
        real = os.rename
        calls = []

        def paused(a, b):
            real(a, b)
            calls.append(a)
            if len(calls) == 1:
                print("swapping", flush=True)
                time.sleep(2)  # SIGTERM arrives here, held back until the swap is done
        generate.os.rename = paused
    generate.generate_all({target!r}, ["whipple_toroidal"], [])
    print("finished", flush=True)
""")


def _interrupt(tmp_path, phase, cue):
    target = _old_tree(tmp_path)
    script = CHILD.format(root=str(ROOT), phase=phase, target=str(target))
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        seen = []
        while not seen or seen[-1] not in (cue, ""):  # progress lines come first
            seen.append(proc.stdout.readline().strip() if proc.poll() is None else "")
        assert seen[-1] == cue, (seen, proc.stderr.read())
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, err  # stopped by the signal, cleanly
    assert "finished" not in out and "Traceback" not in err
    return target


def test_sigterm_while_writing_leaves_the_old_tree_and_nothing_else(tmp_path):
    target = _interrupt(tmp_path, "write", "writing")
    assert _tree(target) == OLD
    assert _siblings(tmp_path) == []


def test_sigterm_during_the_swap_finishes_it_then_stops(tmp_path):
    start = time.perf_counter()
    target = _interrupt(tmp_path, "swap", "swapping")
    tree = _tree(target)
    assert tree["whipple_toroidal.c"] == "new .c\n" and "stale_only_in_old.h" not in tree
    assert _siblings(tmp_path) == []
    assert time.perf_counter() - start < 30
