// The viewer window: GLFW + OpenGL 3.3 core + ImGui, the loop that turns
// input, panel edits and script commands into ViewParams changes, restarts
// the render session on any change, and draws the newest pass.
#pragma once

#include "view_command.h"

namespace pv {

// Runs until the window is closed or the script quits. Returns the exit
// status: 0; 2 for bad input (scene, script, settings) or no display.
int run_viewer(const ViewCommand& cmd);

}  // namespace pv
