#!/usr/bin/env bash
# Runs a command where OpenGL can render without a screen: directly when a
# display exists or VTK was built with OSMesa, otherwise under Xvfb (Debian's
# VTK is GLX-only; Mesa llvmpipe then gives OpenGL 4.5 with tessellation).
set -euo pipefail
osmesa_vtk() {
  grep -rqsE "^#[[:space:]]*define VTK_OPENGL_HAS_OSMESA" /usr/include/vtk-*/vtkRenderingOpenGLConfigure.h \
    /usr/include/paraview-*/vtkRenderingOpenGLConfigure.h 2>/dev/null
}
if [ -n "${DISPLAY:-}" ] || osmesa_vtk; then
  exec "$@"
fi
# -noreset: by default Xvfb resets whenever its last client disconnects, and a
# client connecting during that reset is refused ("bad X server connection").
# Two clients connecting in a loop saw 5 % refused without it, none with it.
exec xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" "$@"
