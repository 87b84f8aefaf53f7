#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image.
{# gradescope.build_autograder_zip renders it: every value arrives quoted for the shell
    (shlex.quote), so it stands outside double quotes. #}
set -euo pipefail
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV=${ROBOGRADE_VENV:-{{ venv }}}
# robograde needs Python 3.11 or newer (tomllib); Gradescope's Ubuntu images ship older ones.
# The worker's isolation without namespaces (Gradescope refuses them) needs libseccomp.
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null && "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        PYTHON="$(command -v "$candidate")"; break
    fi
done
PACKAGES=""
[ -n "$PYTHON" ] || PACKAGES="python3.11 python3.11-venv"
ldconfig -p | grep -q 'libseccomp[.]so[.]2' || PACKAGES="$PACKAGES libseccomp2"
if [ -n "$PACKAGES" ]; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PACKAGES
    [ -n "$PYTHON" ] || PYTHON="$(command -v python3.11)"
fi
# The venv lives outside /autograder/source and is world-readable: the student's uid runs
# this interpreter. The engine is copied in (no editable install), so nothing of it is read
# from the locked source folder.
"$PYTHON" -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check "$SOURCE"/{{ project }}
chmod -R a+rX "$VENV"
chmod 700 "$SOURCE"
chmod 600 "$SOURCE"/{{ project }}/{{ secret_file }}
