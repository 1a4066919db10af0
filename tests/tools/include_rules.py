#!/usr/bin/python3
"""Checks every project #include against the folders' link rules
(docs/design.md "Folders and include rules"): a file may include headers of
its own folder and of the folders listed for it, never of others. Exits 1
naming every offending line."""
import pathlib
import re
import sys

# folder -> folders whose headers it may include (besides its own)
RULES = {
    "common": [],
    "worker": ["common"],
    "coordinator/nn": ["common"],
    "coordinator/files": ["common"],
    "coordinator/ga": ["common"],
    "coordinator/adversary": ["coordinator/nn", "coordinator/files", "common"],
    "coordinator/cluster": ["common", "worker"],
    "coordinator/run": ["coordinator/adversary", "coordinator/ga", "coordinator/files", "worker", "common",
                        "coordinator/cluster/evaluator.hpp"],
    "coordinator/app": ["coordinator/run", "coordinator/cluster", "coordinator/adversary", "coordinator/ga",
                        "coordinator/files", "coordinator/nn", "worker", "common"],
    "tools": ["coordinator/cluster", "coordinator/adversary", "coordinator/files", "coordinator/nn", "worker",
              "common"],
}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def folder_of(rel):
    """The rule folder a source file belongs to (longest match), or None."""
    best = None
    for folder in RULES:
        if rel.startswith(folder + "/") and (best is None or len(folder) > len(best)):
            best = folder
    return best


def allowed(folder, header):
    if header.startswith(folder + "/"):
        return True
    if "/" not in header:  # a sibling header included without a folder
        return True
    return any(header == a or header.startswith(a + "/") for a in RULES[folder])


def main(root):
    root = pathlib.Path(root)
    bad = []
    checked = 0
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".cpp", ".hpp", ".h") or "build" in path.relative_to(root).parts[:1]:
            continue
        rel = path.relative_to(root).as_posix()
        folder = folder_of(rel)
        if folder is None:
            continue
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            checked += 1
            header = m.group(1)
            if not allowed(folder, header):
                bad.append(f"{rel}:{n}: {folder}/ may not include \"{header}\"")
    for b in bad:
        print(b)
    print(f"include rules: {checked} includes checked, {len(bad)} break the rules")
    return 1 if bad else 0


def self_test():
    """The checker finds a run/ file reaching the DDS evaluator and a common/
    file reaching up into worker/, and passes the allowed includes."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        root = pathlib.Path(d)
        files = {
            "coordinator/run/a.cpp": '#include "coordinator/cluster/evaluator.hpp"\n'
                                     '#include "coordinator/cluster/dds_evaluator.hpp"\n',
            "common/b.hpp": '#include "common/rng.hpp"\n#include "worker/vec3.hpp"\n',
            "coordinator/nn/c.cpp": '#include "c.hpp"\n#include "common/rng.hpp"\n',
        }
        for rel, text in files.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_text(text)
        import io, contextlib
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = main(root)
        text = out.getvalue()
        ok = (rc == 1 and "a.cpp:2:" in text and "b.hpp:2:" in text and "a.cpp:1:" not in text
              and "c.cpp" not in text and "2 break the rules" in text)
        print(text, end="")
        print("self-test", "passed" if ok else "FAILED")
        return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        sys.exit(self_test())
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2]))
