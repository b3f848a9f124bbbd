// Offscreen rendering of report scenes and plots to PNG with VTK (confined to the .cpp files).
// Needs an X display; EnsureDisplay() starts a private Xvfb when none is set.
#pragma once

#include "studio_app/report/scene.h"

#include <string>
#include <vector>

namespace hullcap::report {

// Renders the scene from a view into a PNG file. Throws InputError when the file cannot be written
// or no display could be opened.
void RenderScenePng(const Scene& scene, const SceneView& view, int width, int height, const std::string& png_path);

struct PlotSeries {
  std::string name;
  std::vector<double> values;  // one per x
};

// Line plot of several series over x (e.g. joint angles in degrees over frames) into a PNG file.
void WriteLinePlotPng(const std::string& title, const std::string& x_label, const std::string& y_label,
                      const std::vector<double>& x, const std::vector<PlotSeries>& series, int width, int height,
                      const std::string& png_path);

}  // namespace hullcap::report
