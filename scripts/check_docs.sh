#!/usr/bin/env bash
# Runs the commands README.md and docs/*.md show, from a scratch copy of the root after the quick
# demo (scripts/check_docs.py: markers, time rule, what it checks). ctest: Docs.RunAsWritten (label
# docs, `make test-all`, about 20 minutes) and Docs.OptionsExist (label unit, seconds).
#   bash scripts/check_docs.sh [--options-only] [--keep] [--demo DIR] [--only TEXT]
set -euo pipefail
exec /usr/bin/python3 "$(dirname "$0")/check_docs.py" "$@"
