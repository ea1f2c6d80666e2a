#!/usr/bin/env bash
# Regenerates the key reference of cases/README.md from `jetsph keys` (the readers' own schema).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/jetsph}
keys=$("$bin" keys)
python3 - "$keys" <<'PY'
import sys
keys = sys.argv[1].strip()
path = "cases/README.md"
text = open(path, encoding="utf-8").read()
b, e = "<!-- keys:begin -->", "<!-- keys:end -->"
head, rest = text.split(b, 1)
tail = rest.split(e, 1)[1]
open(path, "w", encoding="utf-8").write(f"{head}{b}\n{keys}\n{e}{tail}")
PY
echo "updated cases/README.md"
