#!/usr/bin/env python3
"""Mutation fuzzing of latnav's readers through the command line (issue 19).

Takes the valid example inputs of each input kind the CLI reads, makes mutants of them (numbers set
to nan / inf / -inf / 1e308 / 2147483648 / -1, byte flips, truncation, deleted and duplicated
lines, wrong YAML/JSON types, deep nesting, garbage), runs the matching `latnav` command on each
with a timeout and classifies the run:

  clean_error     exit 2 and standard error names the mutated file
  error_unnamed   exit 2, but the message does not name the file (or is a bare library error)
  accepted        exit 0 (or 1, 3..7: a result; the mutant was read as valid)
  nan_accepted    the mutant put nan/inf into a numeric field and the command gave a result
                  (exit 0, 1 or 3..7) instead of an error
  nan_output      a file latnav wrote (or its standard output) contains nan
  crash           killed by a signal (or a sanitizer's report)
  hang            still running at the timeout

Deterministic for a given --seed (the mutants, their order and their names). Prints a table per
input kind; writes every crash, hang, nan_accepted, nan_output and error_unnamed case to
--out/failures/<kind>/<id>/ (the mutant, the command, its output) for replay:

  python3 scripts/mutate-cli.py --count 4000 --jobs 2            # build/latnav, ../shared/data
  python3 scripts/mutate-cli.py --kinds mprim,urdf --count 200 --seed 7
  sh build/mutate/failures/urdf/00042/replay.sh                  # one case again

Standard library only. docs/fuzzing.md describes the kinds and the classes.
"""
import argparse
import concurrent.futures
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

NUMBER = re.compile(rb"(?<![A-Za-z_0-9.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![A-Za-z_0-9])")
NONFINITE = [b"nan", b"inf", b"-inf", b"NaN", b".nan", b".inf"]
HUGE = [b"1e308", b"2147483648", b"-1", b"-1e308", b"4294967296", b"0"]
# A NaN as latnav's writers would print it: printf's "nan" / "-nan", YAML's ".nan" (prose such as
# "1 NaN points skipped" is not a value).
NAN_WORD = re.compile(rb"(?<![A-Za-z_])(?:[-+]?nan|\.nan|\.NaN|\.NAN)(?![A-Za-z_])")


# --- input kinds ------------------------------------------------------------------------------
# Each kind: the seed files (globs relative to the repository or to DATA), the command (a function
# of the mutant's path and a scratch folder, giving argv without the latnav binary), whether the
# file is YAML/JSON (type and nesting mutants), and which lines may hold nan legitimately (a
# PCD's points: NaN is how PCL marks a missing return).


class Kind:
    def __init__(self, name, seeds, command, syntax="text", nan_ok=None, companions=None, place="", links=None,
                 number_lines=None):
        self.name, self.seeds, self.command, self.syntax = name, seeds, command, syntax
        self.nan_ok = nan_ok  # function(line bytes, line index, all lines) -> True when nan is legitimate there
        self.companions = companions or []  # files copied beside the mutant (a map's PGM)
        self.place = place  # the mutant's folder inside the scratch folder ("profiles": ../examples works)
        self.links = links or {}  # scratch-folder entries linked to the repository's
        self.number_lines = number_lines  # only these lines' numbers are read (CARMEN: the laser messages)


def pcd_nan_ok(line, index, lines, at):
    # Lines after "DATA ascii" are points; NaN coordinates are PCL's missing returns.
    for i in range(index):
        if lines[i].startswith(b"DATA"):
            return True
    return False


def token_index(line, at):
    return len(line[:at].split())


def carmen_nan_ok(line, index, lines, at):
    # Ranges are documented "inf or nan: no return": FLASER n r1..rn, ROBOTLASER1's 7 header
    # fields, n, r1..rn.
    t = line.split()
    k = token_index(line, at)
    try:
        if t[0] == b"FLASER":
            return 2 <= k < 2 + int(t[1])
        if t[0] == b"ROBOTLASER1":
            return 9 <= k < 9 + int(t[8])
        if t[0] == b"PARAM":  # PARAM name value host timestamp: only the value is read
            return k != 2
    except (ValueError, IndexError):
        pass
    return False


def scan_csv_nan_ok(line, index, lines, at):
    # The last column holds the ranges ("inf or nan: no return").
    return line[:at].count(b",") >= 7


def urdf_nan_ok(line, index, lines, at):
    # What latnav never reads: comments, inertial blocks, and a visual or collision whose geometry is a mesh.
    before = b"\n".join(lines[:index] + [line[:at]])
    if before.rfind(b"<!--") > before.rfind(b"-->") or b"<color" in line:
        return True
    if before.rfind(b"<gazebo") > before.rfind(b"</gazebo>"):  # simulator settings
        return True
    opened = None
    for i in range(index, -1, -1):
        m = re.search(rb"<(/?)(inertial|visual|collision)\b", lines[i])
        if m:
            opened = None if m.group(1) else (m.group(2), i)
            break
    if opened is None:
        return False
    if opened[0] == b"inertial":
        return True
    for j in range(opened[1], len(lines)):
        if b"<mesh" in lines[j]:
            return True
        if re.search(rb"</(visual|collision)>", lines[j]):
            return False
    return False


def kinds(data):
    d = lambda p: os.path.join(data, p)
    r = lambda p: os.path.join(ROOT, p)
    env1, pr2 = d("sbpl/nav3d/env1.cfg"), d("sbpl/mprim/pr2.mprim")
    urdf = r("examples/vehicles/ackermann_car.urdf")
    site = r("examples/site")
    return [
        Kind("mprim", [d("sbpl/mprim/*.mprim")], lambda f, o: ["primitives", "check", f]),
        Kind("mprim_plan", [d("sbpl/mprim/pr2.mprim")],
             lambda f, o: ["plan", "--sbpl-env", env1, "--mprim", f, "--out", o + "/plan.csv"]),
        Kind("nav2_json", [d("primitives/nav2/*.json")], lambda f, o: ["primitives", "check", f], syntax="json"),
        Kind("sbpl_cfg", [env1], lambda f, o: ["plan", "--sbpl-env", f, "--mprim", pr2, "--out", o + "/plan.csv"]),
        Kind("map_yaml", [r("examples/maps/campus.yaml")],
             lambda f, o: ["plan", "--planner", "grid", "--map", f, "--start", "1,1,0", "--goal", "3,3,0",
                           "--out", o + "/path.csv"], syntax="yaml", companions=[r("examples/maps/campus.pgm")]),
        Kind("pgm", [r("examples/maps/campus.pgm")],
             lambda f, o: ["plan", "--planner", "grid", "--map", write_map_yaml(f, o), "--start", "1,1,0",
                           "--goal", "3,3,0", "--out", o + "/path.csv"]),
        # Numbers only in what latnav reads: the laser messages and PARAM (ODOM, TRUEPOS, ... are skipped).
        Kind("carmen", [r("tests/data/carmen/*.log")],
             lambda f, o: ["map", "build", "--scans", f, "--resolution", "0.1", "--out", o + "/map.yaml"],
             number_lines=re.compile(rb"(FLASER|ROBOTLASER1|PARAM) "), nan_ok=carmen_nan_ok),
        Kind("scan_csv", [r("examples/site/scans.csv")],
             lambda f, o: ["map", "build", "--scans", f, "--resolution", "0.25", "--out", o + "/map.yaml"],
             nan_ok=scan_csv_nan_ok),
        Kind("pcd", [r("fuzz/corpus/pcd/*.pcd")],
             lambda f, o: ["map", "build", "--clouds", f, "--resolution", "0.1", "--out", o + "/map.yaml"],
             nan_ok=pcd_nan_ok),
        Kind("urdf", [r("examples/vehicles/*.urdf"), d("urdf/*.urdf")], lambda f, o: ["vehicle", "show", f],
             nan_ok=urdf_nan_ok),
        Kind("limits", [r("examples/vehicles/ackermann_car.limits.yaml")],
             lambda f, o: ["vehicle", "show", urdf, "--limits", f], syntax="yaml"),
        Kind("profile", [r("profiles/*.yaml")], lambda f, o: ["profile", "check", f], syntax="yaml",
             place="profiles", links={"examples": r("examples")}),
        Kind("trajectory_csv", [r("examples/site/demos/edge1.csv"), r("examples/site/demos/heldout.csv")],
             lambda f, o: ["evaluate", "mhd", "--reference", f, "--trajectories", r("examples/site/demos/edge2.csv")]),
        Kind("feature_set", [r("features/standard.yaml"), r("features/covert.yaml")],
             lambda f, o: features_build(site, o, set_=f), syntax="yaml"),
        Kind("intel", [r("examples/intel/site_zones.yaml")], lambda f, o: features_build(site, o, intel=f),
             syntax="yaml"),
        Kind("camera", [r("examples/site/camera.yaml")], lambda f, o: features_build(site, o, camera=f),
             syntax="yaml"),
        Kind("classes", [r("examples/site/classes.yaml")], lambda f, o: features_build(site, o, classes=f),
             syntax="yaml"),
        Kind("keyframes", [r("examples/site/keyframes.yaml")],
             lambda f, o: features_build(site, o, keyframes=f), syntax="yaml",
             companions=[r("examples/site/images")]),
    ]


def write_map_yaml(pgm, scratch):
    path = os.path.join(os.path.dirname(pgm), "m.yaml")
    with open(path, "w") as y:
        y.write("image: %s\nmode: trinary\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % os.path.basename(pgm))
    return path


def features_build(site, scratch, set_=None, intel=None, camera=None, classes=None, keyframes=None):
    return ["features", "build", "--set", set_ or os.path.join(ROOT, "features/standard.yaml"),
            "--grid", "80,80,0.25,0,0", "--scans", os.path.join(site, "scans.csv"),
            "--camera", camera or os.path.join(site, "camera.yaml"),
            "--keyframes", keyframes or os.path.join(site, "keyframes.yaml"),
            "--classes", classes or os.path.join(site, "classes.yaml"),
            "--masks", os.path.join(site, "comms.png"),
            "--intel", intel or os.path.join(ROOT, "examples/intel/site_zones.yaml"),
            "--missing-empty", "--out", os.path.join(scratch, "stack")]


# --- mutators ---------------------------------------------------------------------------------
# Each returns (mutant bytes, description, nonfinite) where nonfinite says a nan/inf went into a
# numeric field.

def yaml_scalar(line, a, b):
    """The number is a whole YAML scalar (key: 1.5, [1, 2], - 3), not part of a text."""
    before = line[:a].rstrip()
    after = line[b:b + 1]
    return (before == b"" or before[-1:] in (b":", b"[", b",", b"-", b"{")) and after in (b"", b" ", b",", b"]", b"}", b"\r")


def comment_free_numbers(text, kind):
    """Number spans outside # comments (a comment's numbers are read by nobody)."""
    spans = []
    lines = text.split(b"\n")
    pos = 0
    for i, line in enumerate(lines):
        cut = line.find(b"#") if kind.name not in ("pgm",) else -1
        body = line if cut < 0 else line[:cut]
        if kind.number_lines is not None and not kind.number_lines.match(line):
            body = b""
        for m in NUMBER.finditer(body):
            if kind.nan_ok and kind.nan_ok(line, i, lines, m.start()):
                continue
            if kind.syntax == "yaml" and not yaml_scalar(body, m.start(), m.end()):
                continue
            # Costs take .inf for lethal (documented): only nan is wrong there.
            lethal_ok = bool(re.search(rb"cost\w*\s*:\s*$", body[:m.start()]))
            spans.append((pos + m.start(), pos + m.end(), lethal_ok))
        pos += len(line) + 1
    return spans


def m_number(rng, text, kind, nonfinite):
    if kind.name == "pgm":  # only the header's numbers (the pixels are binary)
        head = text[:64]
        spans = [(m.start(), m.end(), False) for m in NUMBER.finditer(head)]
    else:
        spans = comment_free_numbers(text, kind)
    if not spans:
        return None
    a, b, lethal_ok = rng.choice(spans)
    value = rng.choice(([b"nan", b".nan", b"NaN"] if lethal_ok else NONFINITE) if nonfinite else HUGE)
    return text[:a] + value + text[b:], "number %r -> %s" % (text[a:b].decode(errors="replace"), value.decode()), nonfinite


def m_flip(rng, text, kind):
    if not text:
        return None
    b = bytearray(text)
    n = rng.randint(1, 4)
    for _ in range(n):
        i = rng.randrange(len(b))
        b[i] ^= 1 << rng.randrange(8)
    return bytes(b), "%d bit flips" % n, False


def m_truncate(rng, text, kind):
    if len(text) < 2:
        return None
    i = rng.randrange(1, len(text))
    return text[:i], "truncated at byte %d of %d" % (i, len(text)), False


def m_lines(rng, text, kind, duplicate):
    lines = text.split(b"\n")
    if len(lines) < 2:
        return None
    i = rng.randrange(len(lines))
    if duplicate:
        lines.insert(i, lines[i])
    else:
        del lines[i]
    return b"\n".join(lines), ("duplicated" if duplicate else "deleted") + " line %d" % (i + 1), False


YAML_WRONG = [b"[1, 2]", b"{a: 1}", b"text", b"''", b"~", b"[[[]]]", b"-", b"!!binary AAAA", b"*undefined"]
JSON_WRONG = [b'"text"', b"[]", b"{}", b"null", b"true", b"[1, 2]", b'{"a": 1}']


def m_type(rng, text, kind):
    if kind.syntax == "json":
        spans = [(m.start(), m.end()) for m in NUMBER.finditer(text)]
        spans += [(m.start(), m.end()) for m in re.finditer(rb'"[^"\n]*"(?=\s*[,}\]])', text)]
        if not spans:
            return None
        a, b = rng.choice(spans)
        v = rng.choice(JSON_WRONG)
        return text[:a] + v + text[b:], "value %r -> %s" % (text[a:b][:20].decode(errors="replace"), v.decode()), False
    values = [(m.start(1), m.end(1)) for m in re.finditer(rb":[ \t]+([^#\n]+)", text)]
    values += [(m.start(1), m.end(1)) for m in re.finditer(rb"^[ \t]*- ([^#\n]+)", text, re.M)]
    if not values:
        return None
    a, b = rng.choice(values)
    v = rng.choice(YAML_WRONG)
    return text[:a] + v + text[b:], "value %r -> %s" % (text[a:b][:20].decode(errors="replace"), v.decode()), False


def m_nesting(rng, text, kind):
    depth = rng.choice([1000, 100000, 1000000])
    if kind.syntax == "json":
        spans = [(m.start(), m.end()) for m in NUMBER.finditer(text)]
        if not spans:
            return None
        a, b = rng.choice(spans)
        return text[:a] + b"[" * depth + text[a:b] + b"]" * depth + text[b:], "value nested %d deep" % depth, False
    values = [(m.start(1), m.end(1)) for m in re.finditer(rb":[ \t]+([^#\n]+)", text)]
    if not values:
        return None
    a, b = rng.choice(values)
    return text[:a] + b"[" * depth + b"1" + b"]" * depth + text[b:], "value nested %d deep" % depth, False


def m_garbage(rng, text, kind):
    n = rng.choice([1, 16, 4096])
    junk = bytes(rng.randrange(256) for _ in range(n))
    if rng.random() < 0.3:
        return junk, "replaced by %d random bytes" % n, False
    i = rng.randrange(len(text) + 1)
    return text[:i] + junk + text[i:], "%d random bytes at %d" % (n, i), False


def mutate(rng, text, kind):
    """One mutant: tries mutators until one applies."""
    choices = [
        (6, lambda: m_number(rng, text, kind, True)),
        (3, lambda: m_number(rng, text, kind, False)),
        (2, lambda: m_flip(rng, text, kind)),
        (1, lambda: m_truncate(rng, text, kind)),
        (1, lambda: m_lines(rng, text, kind, False)),
        (1, lambda: m_lines(rng, text, kind, True)),
        (1, lambda: m_garbage(rng, text, kind)),
    ]
    if kind.syntax in ("yaml", "json"):
        choices += [(2, lambda: m_type(rng, text, kind)), (1, lambda: m_nesting(rng, text, kind))]
    total = sum(w for w, _ in choices)
    for _ in range(20):
        x = rng.uniform(0, total)
        for w, f in choices:
            x -= w
            if x <= 0:
                out = f()
                if out is not None and out[0] != text:
                    return out
                break
    return m_garbage(rng, text, kind)


# --- running ----------------------------------------------------------------------------------

def run_one(job):
    latnav, kind, ident, seed_path, mutant, desc, nonfinite, timeout, workdir = job
    scratch = os.path.join(workdir, "%s-%05d" % (kind.name, ident))
    os.makedirs(scratch, exist_ok=True)
    base = os.path.basename(seed_path)
    for c in kind.companions:
        dst = os.path.join(scratch, os.path.basename(c))
        if os.path.isdir(c):
            shutil.copytree(c, dst, dirs_exist_ok=True)
        else:
            shutil.copy(c, dst)
    for name, target in kind.links.items():
        os.symlink(target, os.path.join(scratch, name))
    os.makedirs(os.path.join(scratch, kind.place), exist_ok=True)
    path = os.path.join(scratch, kind.place, base)
    with open(path, "wb") as f:
        f.write(mutant)
    out = os.path.join(scratch, "out")
    os.makedirs(out, exist_ok=True)
    argv = [latnav] + kind.command(path, out)
    try:
        p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout, cwd=scratch)
        rc, so, se = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        rc, so, se = None, e.stdout or b"", e.stderr or b""
    nan_written = bool(NAN_WORD.search(so))
    for dirpath, _, files in os.walk(out):
        for fn in files:
            try:
                with open(os.path.join(dirpath, fn), "rb") as f:
                    body = f.read(1 << 22)
            except OSError:
                continue
            if b"\0" not in body[:4096] and NAN_WORD.search(body):
                nan_written = True
    if rc is None:
        cls = "hang"
    elif rc < 0 or rc >= 128 or b"ERROR: AddressSanitizer" in se or b"runtime error:" in se:
        cls = "crash"
    elif rc == 2:
        msg = se.decode(errors="replace") + so.decode(errors="replace")
        named = base in msg or os.path.splitext(base)[0] in msg
        cls = "clean_error" if named and "bad_alloc" not in msg else "error_unnamed"
    elif nonfinite and rc in (0, 1, 3, 4, 5, 6, 7):  # a result, not an error: the nan was taken as a number
        cls = "nan_accepted"
    else:
        cls = "accepted"
    if nan_written and cls == "accepted":  # (an error's message may quote the nan it refused)
        cls = "nan_output"
    keep = cls in ("crash", "hang", "nan_accepted", "nan_output", "error_unnamed")
    result = {"kind": kind.name, "id": ident, "seed": base, "desc": desc, "class": cls, "rc": rc,
              "stderr": se.decode(errors="replace")[-2000:], "argv": argv, "scratch": scratch}
    if not keep:
        shutil.rmtree(scratch, ignore_errors=True)
    return result


def save_failure(res, outdir):
    dst = os.path.join(outdir, "failures", res["kind"], "%05d" % res["id"])
    if os.path.exists(dst):
        shutil.rmtree(dst)
    shutil.move(res["scratch"], dst)
    argv = [a.replace(res["scratch"], ".") for a in res["argv"]]
    with open(os.path.join(dst, "replay.sh"), "w") as f:
        f.write("# %s: %s (%s, exit %s)\ncd \"$(dirname \"$0\")\" && %s\n" % (
            res["kind"], res["desc"], res["class"], res["rc"], " ".join("'%s'" % a for a in argv)))
    with open(os.path.join(dst, "stderr.txt"), "w") as f:
        f.write(res["stderr"])


CLASSES = ["clean_error", "error_unnamed", "accepted", "nan_accepted", "nan_output", "crash", "hang"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--latnav", default=os.path.join(ROOT, "build", "latnav"))
    ap.add_argument("--data", default=os.environ.get("LATNAV_DATA", os.path.join(ROOT, "..", "shared", "data")))
    ap.add_argument("--count", type=int, default=4000, help="mutants in all, shared evenly by the kinds")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--kinds", default="", help="comma-separated kinds (default: all)")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "mutate"))
    ap.add_argument("--list", action="store_true", help="list the kinds and their seeds")
    ap.add_argument("--table", metavar="RESULTS", help="only print the table of a results.jsonl (a run cut short)")
    a = ap.parse_args()
    if a.table:
        return 1 if print_table(a.table, os.path.dirname(a.table)) else 0
    import glob

    all_kinds = kinds(os.path.abspath(a.data))
    if a.kinds:
        want = a.kinds.split(",")
        unknown = [k for k in want if k not in {x.name for x in all_kinds}]
        if unknown:
            sys.exit("mutate-cli: unknown kind(s) %s" % ", ".join(unknown))
        all_kinds = [k for k in all_kinds if k.name in want]
    seeds = {}
    for k in all_kinds:
        files = sorted(f for g in k.seeds for f in glob.glob(g) if os.path.isfile(f))
        if not files:
            print("mutate-cli: %s skipped: no seed files (%s)" % (k.name, ", ".join(k.seeds)), file=sys.stderr)
            continue
        seeds[k.name] = files
    if a.list:
        for k in all_kinds:
            print(k.name, " ".join(seeds.get(k.name, [])))
        return 0
    if not os.access(a.latnav, os.X_OK):
        sys.exit("mutate-cli: %s is not an executable (build latnav, or --latnav PATH)" % a.latnav)
    a.out = os.path.abspath(a.out)  # the commands run inside their scratch folders
    os.makedirs(a.out, exist_ok=True)
    shutil.rmtree(os.path.join(a.out, "failures"), ignore_errors=True)
    workdir = tempfile.mkdtemp(prefix="scratch-", dir=a.out)
    active = [k for k in all_kinds if k.name in seeds]
    per_kind = max(1, a.count // max(1, len(active)))
    rng = random.Random(a.seed)
    jobs = []
    # Each seed file itself first: a seed that is not accepted says the command is wrong.
    for k in active:
        for s in seeds[k.name]:
            with open(s, "rb") as f:
                jobs.append((a.latnav, k, len(jobs), s, f.read(), "the seed itself", False, a.timeout, workdir))
    nseeds = len(jobs)
    for k in active:
        texts = []
        for s in seeds[k.name]:
            with open(s, "rb") as f:
                texts.append((s, f.read()))
        for _ in range(per_kind):
            s, t = rng.choice(texts)
            mutant, desc, nonfinite = mutate(rng, t, k)
            jobs.append((a.latnav, k, len(jobs), s, mutant, desc, nonfinite, a.timeout, workdir))
    # Kinds interleaved (in a fixed order): a run cut short has results of every kind.
    mutants = jobs[nseeds:]
    random.Random(a.seed + 1).shuffle(mutants)
    jobs = jobs[:nseeds] + mutants
    print("mutate-cli: %d seeds, %d mutants of %d kinds, %d workers, seed %d" %
          (nseeds, len(jobs) - nseeds, len(active), a.jobs, a.seed), file=sys.stderr)
    bad_seeds = []
    done = 0
    results = open(os.path.join(a.out, "results.jsonl"), "w")
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for res in pool.map(run_one, jobs):
            done += 1
            if res["id"] < nseeds:
                if res["rc"] not in (0, 1, 3, 4, 5, 6, 7):
                    bad_seeds.append(res)
                shutil.rmtree(res["scratch"], ignore_errors=True)
                continue
            results.write(json.dumps({k: res[k] for k in ("kind", "id", "seed", "desc", "class", "rc")}) + "\n")
            results.flush()
            if os.path.exists(res["scratch"]):
                save_failure(res, a.out)
            if done % 200 == 0:
                print("mutate-cli: %d of %d" % (done, len(jobs)), file=sys.stderr)
    results.close()
    shutil.rmtree(workdir, ignore_errors=True)
    for b in bad_seeds:
        print("mutate-cli: seed %s of %s not accepted (exit %s): %s" % (b["seed"], b["kind"], b["rc"],
                                                                         b["stderr"].strip()[-300:]), file=sys.stderr)
    return 1 if print_table(os.path.join(a.out, "results.jsonl"), a.out) or bad_seeds else 0


def print_table(path, outdir):
    """The table of a results.jsonl (also of a run cut short: --table FILE). Returns the count of
    crashes, hangs, nan_accepted and nan_output."""
    table = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            table.setdefault(r["kind"], {c: 0 for c in CLASSES})[r["class"]] += 1
    if not table:
        print("mutate-cli: no results in %s" % path)
        return 0
    width = max(len(k) for k in table) + 2
    print("%-*s %6s " % (width, "kind", "total") + " ".join("%13s" % c for c in CLASSES))
    totals = {c: 0 for c in CLASSES}
    for k, row in table.items():
        print("%-*s %6d " % (width, k, sum(row.values())) + " ".join("%13d" % row[c] for c in CLASSES))
        for c in CLASSES:
            totals[c] += row[c]
    print("%-*s %6d " % (width, "all", sum(totals.values())) + " ".join("%13d" % totals[c] for c in CLASSES))
    print("failing cases (crash, hang, nan_accepted, nan_output, error_unnamed): %s" %
          os.path.join(outdir, "failures"))
    return totals["crash"] + totals["hang"] + totals["nan_accepted"] + totals["nan_output"]


if __name__ == "__main__":
    sys.exit(main())
