#!/usr/bin/env bash
# @file render_snapshot.sh
# Renders a jetsph XDMF series to a PNG offscreen (ParaView pvbatch under a virtual X server):
#   tools/render_snapshot.sh OUT/series.xmf frame.png [TIME_INDEX] [--color rho] [--view iso]
# Arguments are those of perf/paraview_render.py.
# Needs: apt-get install --no-install-recommends paraview python3-paraview xvfb
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# xvfb-run's default screen is 8 bits deep and has no OpenGL visual, so ask for 24 bits.
# Now and then pvbatch starts before the X server accepts connections ("bad X server
# connection", SIGABRT = exit 134): only that is retried, script errors (exit 1) are not.
for attempt in 1 2 3; do
  xvfb-run -a -s "-screen 0 1920x1200x24" pvbatch "${here}/../perf/paraview_render.py" "$@"
  rc=$?
  [[ ${rc} -ne 134 ]] && exit "${rc}"
  echo "render_snapshot.sh: pvbatch aborted (attempt ${attempt}), retrying" >&2
  sleep 1
done
exit "${rc}"
