// Phoebus Display Builder panels (.bob, XML version 2.0.0) for the daemon's PVs: Start, Stop,
// Pause and Resume buttons, state and message, the evaluation counter, last and best fitness, a
// table of DOFs (current and best), an XY plot of the fitness history and the beam image from the
// camera's ArrayData. PV names use the macros $(P) (the daemon's prefix) and $(CAM) (the camera's
// areaDetector prefix, image plugin included), so one file serves any beamline.
#pragma once

#include <string>

#include "daemon/service/pv_layout.h"

namespace alignd::daemon {

struct PanelOptions {
    std::string title = "alignd";
    std::string prefix = "BL:ALIGN:";       // default of $(P)
    std::string camera = "BL:CAM:image1:";  // default of $(CAM)
    int camera_width = 640, camera_height = 480;
};

// With layout.dofs empty the DOF table reads the array PVs DofNames/DofCurrent/DofBest (the
// generic panels/alignd.bob); otherwise it has one row per DOF and objective, by name.
std::string generate_panel(const PvLayout& layout, const PanelOptions& options);

}  // namespace alignd::daemon
