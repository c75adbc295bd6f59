"""The scene fuzzer: seeded mutants of the shipped scenes, each run by the emulator binary
(without ROS, a few frames in free mode). Whatever a user's file holds, the emulator exits 0 or 2,
never by a signal and never hangs, and an exit 2 names the file and line of what is wrong.

A failure prints the seed and the mutation; `FUZZ_SEED=<seed> pytest -k test_scene_mutants` runs
that mutant again (FUZZ_COUNT sets how many, default 500)."""
import concurrent.futures
import os
import random
import re
import shutil
import subprocess

import pytest
import yaml

from conftest import EMULATOR_BIN, MODELS

# The shipped scene files (the orders and the controllers' stations are not scenes).
SCENES = sorted(
    os.path.relpath(os.path.join(d, f), MODELS)
    for d, _, files in os.walk(MODELS) for f in files
    if f.endswith(".yaml") and "orders" not in d and f != "stations.yaml")
COUNT = int(os.environ.get("FUZZ_COUNT", "500"))
FIRST_SEED = int(os.environ.get("FUZZ_SEED", "1"))
TIMEOUT_S = 60  # a mutant that runs longer is a hang (a scene starts in about a second here)
NAMES_A_LINE = re.compile(r"\S+:\d+: ")

NASTY = ["a string", -1, 0, 1e308, -1e308, float("nan"), float("inf"), [], {}, None, "x" * 10000, True, 2 ** 63]


# --- mutations of the parsed tree -------------------------------------------------------------
def _paths(node, path=()):
    """Every (container path, key) in a YAML tree, maps and lists alike."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield path, k
            yield from _paths(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield path, i
            yield from _paths(v, path + (i,))


def _at(tree, path):
    for p in path:
        tree = tree[p]
    return tree


def _tree_mutation(rng, tree):
    places = list(_paths(tree))
    if not places:
        return "nothing to mutate", tree
    path, key = rng.choice(places)
    parent = _at(tree, path)
    if rng.random() < 0.25:
        del parent[key]
        return "deleted %s" % "/".join(map(str, path + (key,))), tree
    value = rng.choice(NASTY)
    parent[key] = value
    return "replaced %s by %r" % ("/".join(map(str, path + (key,))),
                                  value if not isinstance(value, str) else value[:20]), tree


# --- mutations of the text --------------------------------------------------------------------
def _text_mutation(rng, text):
    lines = text.splitlines(keepends=True)
    kind = rng.choice(["duplicate_key", "indent", "truncate", "bytes", "include_cycle", "missing_include", "nest"])
    if kind == "nest":  # a value nested deeper than any parser should follow
        valued = [i for i, l in enumerate(lines) if re.match(r"^\s*[A-Za-z_]+: \S", l)]
        if valued:
            i = rng.choice(valued)
            depth = rng.choice([50, 500, 5000, 50000])
            key = lines[i][:lines[i].index(":") + 1]
            lines[i] = key + " " + "[" * depth + "]" * depth + "\n"
            return "nested %d deep at line %d" % (depth, i + 1), "".join(lines)
    if kind == "duplicate_key":
        keyed = [i for i, l in enumerate(lines) if re.match(r"^\s*[A-Za-z_]+:", l)]
        if keyed:
            i = rng.choice(keyed)
            lines.insert(i + 1, lines[i])
            return "duplicated line %d" % (i + 1), "".join(lines)
    if kind == "indent" and lines:
        i = rng.randrange(len(lines))
        lines[i] = " " * rng.randint(1, 3) + lines[i]
        return "indented line %d" % (i + 1), "".join(lines)
    if kind == "truncate" and text:
        at = rng.randrange(len(text))
        return "truncated at byte %d" % at, text[:at]
    if kind == "bytes" and text:
        at = rng.randrange(len(text))
        junk = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64))).decode("latin-1")
        return "%d random bytes at %d" % (len(junk), at), text[:at] + junk + text[at + len(junk):]
    if kind == "include_cycle":
        return "includes itself", "include: [%s]\n" % "SELF" + _without_include(text)
    return "includes a missing file", "include: [no_such_file.yaml]\n" + _without_include(text)


def _without_include(text):
    return re.sub(r"(?m)^include:.*\n", "", text)


def make_mutant(seed):
    """(scene file relative to models/, its mutated text, what was done), from the seed alone."""
    rng = random.Random(seed)
    scene = rng.choice(SCENES)
    with open(os.path.join(MODELS, scene)) as f:
        text = f.read()
    if rng.random() < 0.5:
        tree = yaml.safe_load(text)
        if isinstance(tree, dict) and tree:
            what, tree = _tree_mutation(rng, tree)
            return scene, yaml.safe_dump(tree, default_flow_style=None, width=1 << 20), what
    what, text = _text_mutation(rng, text)
    return scene, text, what


def run_mutant(models_copy, seed):
    scene, text, what = make_mutant(seed)
    # a folder of its own per mutant, beside the copied models, so that includes resolve
    path = os.path.join(models_copy, os.path.dirname(scene), "mutant_%d.yaml" % seed)
    with open(path, "w", encoding="latin-1", errors="replace") as f:
        f.write(text.replace("include: [SELF]", "include: [%s]" % os.path.basename(path)))
    out = os.path.join(models_copy, "..", "out_%d" % seed)
    try:
        r = subprocess.run([EMULATOR_BIN, path, "--no-ros", "--mode", "free", "--duration", "0.03", "--out", out],
                           capture_output=True, text=True, errors="replace", timeout=TIMEOUT_S)
        rc, err = r.returncode, r.stderr
    except subprocess.TimeoutExpired as e:
        rc, err = "hang", ((e.stderr or b"").decode(errors="replace") if isinstance(e.stderr, bytes)
                           else (e.stderr or ""))
    finally:
        os.remove(path)
        shutil.rmtree(out, ignore_errors=True)
    problem = None
    if rc == "hang":
        problem = "no exit within %d s" % TIMEOUT_S
    elif rc < 0:
        problem = "killed by signal %d" % -rc
    elif rc not in (0, 2):
        problem = "exit %d (only 0 or 2 are allowed)" % rc
    elif rc == 2 and not NAMES_A_LINE.search(err):
        problem = "exit 2 without a file:line"
    return seed, scene, what, rc, problem, err[:600]


@pytest.fixture(scope="module")
def models_copy(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(MODELS, root / "models")
    # a mesh that is empty and one of random bytes, for the mesh mutants
    (root / "models" / "workpieces" / "empty.obj").write_text("")
    (root / "models" / "workpieces" / "noise.stl").write_bytes(
        bytes(random.Random(7).randrange(256) for _ in range(3000)))
    return str(root / "models")


def test_mutants_are_made_from_the_seed_alone():
    assert make_mutant(12345) == make_mutant(12345)
    assert len({make_mutant(s)[2] for s in range(40)}) > 10  # and differ


@pytest.mark.parametrize("mesh", ["empty.obj", "noise.stl", "missing.obj"])
def test_bad_meshes_name_the_file(models_copy, mesh):
    path = os.path.join(models_copy, "workpieces", "mesh_%s.yaml" % mesh.replace(".", "_"))
    with open(path, "w") as f:
        f.write("entities:\n  - name: part\n    shapes: [{mesh: {file: %s}}]\n" % mesh)
    r = subprocess.run([EMULATOR_BIN, path, "--no-ros", "--mode", "free", "--duration", "0.03"],
                       capture_output=True, text=True, timeout=TIMEOUT_S)
    assert r.returncode == 2, r.stderr
    assert "%s:3: mesh: " % path in r.stderr, r.stderr


def test_scene_mutants(models_copy):
    seeds = range(FIRST_SEED, FIRST_SEED + COUNT)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda s: run_mutant(models_copy, s), seeds))
    failures = [r for r in results if r[4]]
    exits = {}
    for r in results:
        exits[r[3]] = exits.get(r[3], 0) + 1
    print("scene mutants: %d run, exits %s" % (len(results), exits))
    assert exits.get(2, 0) > COUNT // 4, "too few mutants were refused: is the fuzzer mutating? %s" % exits
    report = "\n".join("seed %d (%s: %s): %s\n    %s" % (s, scene, what, problem, err.strip().replace("\n", "\n    "))
                       for s, scene, what, _rc, problem, err in failures[:10])
    assert not failures, "%d of %d mutants broke the rules:\n%s" % (len(failures), len(results), report)
