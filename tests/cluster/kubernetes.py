"""The Kubernetes example's manifests (examples/cluster/kubernetes/): each validates strictly against
the Kubernetes API schema (kubernetes-validate, offline; an unknown or misspelt key fails), and each
Indexed Job runs tirelab with `--shard-count` equal to its `completions`, as tirelab requires.

    python tests/cluster/kubernetes.py       (needs kubernetes-validate and PyYAML)
"""

import pathlib
import re
import sys

import kubernetes_validate
import yaml

HERE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "cluster" / "kubernetes"


def main() -> int:
    files = sorted(HERE.glob("*.yaml"))
    assert files, f"no manifests in {HERE}"
    indexed = 0
    for f in files:
        for doc in yaml.safe_load_all(f.read_text()):
            if doc is None:
                continue
            try:
                kubernetes_validate.validate(doc, "1.37.0", strict=True)
            except kubernetes_validate.ValidationError as e:
                print(f"{f.name}: {doc['kind']} {doc['metadata']['name']}: {e.message}", file=sys.stderr)
                return 1
            spec = doc.get("spec", {})
            if doc["kind"] == "Job" and spec.get("completionMode") == "Indexed":
                indexed += 1
                command = " ".join(
                    " ".join(c.get("command", []) + c.get("args", []))
                    for c in spec["template"]["spec"]["containers"]
                )
                m = re.search(r"--shard-count (\d+)", command)
                if not m or int(m.group(1)) != spec["completions"]:
                    print(f"{f.name}: --shard-count is not the Job's completions ({spec['completions']})", file=sys.stderr)
                    return 1
    assert indexed == 2, f"{indexed} Indexed Jobs, expected the study's and the analysis's"
    print(f"ok: {len(files)} Kubernetes manifests validate strictly; {indexed} Indexed Jobs' --shard-count equal their completions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
