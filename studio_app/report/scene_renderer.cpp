// VTK is confined to this file.
#include "studio_app/report/scene_renderer.h"

#include "common/input_error.h"
#include "studio_app/report/headless_display.h"

#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <filesystem>

namespace hullcap::report {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

vtkSmartPointer<vtkActor> MeshActor(const SceneMesh& mesh) {
  vtkNew<vtkPoints> points;
  points->SetNumberOfPoints(vtkIdType(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    points->SetPoint(vtkIdType(i), mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z());
  vtkNew<vtkCellArray> cells;
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t.x(), t.y(), t.z()};
    cells->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(cells);
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(poly);
  normals->SetFeatureAngle(60.0);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(normals->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(mesh.colour.x(), mesh.colour.y(), mesh.colour.z());
  actor->GetProperty()->SetOpacity(mesh.opacity);
  actor->GetProperty()->SetSpecular(0.2);
  return actor;
}

void AddTube(vtkRenderer* renderer, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
             const Eigen::Vector3d& colour) {
  vtkNew<vtkLineSource> line;
  line->SetPoint1(a.x(), a.y(), a.z());
  line->SetPoint2(b.x(), b.y(), b.z());
  vtkNew<vtkTubeFilter> tube;
  tube->SetInputConnection(line->GetOutputPort());
  tube->SetRadius(radius);
  tube->SetNumberOfSides(12);
  tube->CappingOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(tube->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour.x(), colour.y(), colour.z());
  renderer->AddActor(actor);
}

void AddSphere(vtkRenderer* renderer, const Eigen::Vector3d& c, double radius, const Eigen::Vector3d& colour) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(c.x(), c.y(), c.z());
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(12);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour.x(), colour.y(), colour.z());
  renderer->AddActor(actor);
}

void AddCamera(vtkRenderer* renderer, const Camera& cam) {
  // A small pyramid: the centre and the four image corners at 0.25 m depth.
  const Eigen::Vector3d C = cam.Centre();
  const Eigen::Vector2d corners[4] = {{0, 0}, {double(cam.width - 1), 0}, {double(cam.width - 1), double(cam.height - 1)},
                                      {0, double(cam.height - 1)}};
  Eigen::Vector3d p[4];
  for (int i = 0; i < 4; ++i) p[i] = C + 0.25 * cam.PixelRay(corners[i]);
  const Eigen::Vector3d colour(0.2, 0.4, 0.9);
  for (int i = 0; i < 4; ++i) {
    AddTube(renderer, C, p[i], 0.004, colour);
    AddTube(renderer, p[i], p[(i + 1) % 4], 0.004, colour);
  }
}

void AddFloorGrid(vtkRenderer* renderer, const Eigen::Vector3d& centre, double half) {
  const Eigen::Vector3d colour(0.55, 0.55, 0.6);
  for (double s = -half; s <= half + 1e-9; s += 0.5) {
    AddTube(renderer, {centre.x() - half, centre.y() + s, 0}, {centre.x() + half, centre.y() + s, 0}, 0.003, colour);
    AddTube(renderer, {centre.x() + s, centre.y() - half, 0}, {centre.x() + s, centre.y() + half, 0}, 0.003, colour);
  }
}

void WritePng(vtkRenderWindow* window, const std::string& png_path) {
  std::error_code ec;
  const auto parent = std::filesystem::path(png_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png_path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (!std::filesystem::exists(png_path) || std::filesystem::file_size(png_path) == 0)
    throw InputError("cannot write picture '" + png_path + "'");
}

}  // namespace

std::vector<SceneView> StandardViews(const Eigen::Vector3d& centre, double distance) {
  return {{"front", -90.0, 10.0, distance, centre},
          {"side", 0.0, 10.0, distance, centre},
          {"back", 90.0, 10.0, distance, centre},
          {"above", -45.0, 40.0, distance, centre}};
}

void RenderScenePng(const Scene& scene, const SceneView& view, int width, int height, const std::string& png_path) {
  EnsureDisplay();
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  for (const SceneMesh& m : scene.meshes) renderer->AddActor(MeshActor(m));
  for (const SceneBones& s : scene.skeletons) {
    for (const auto& bone : s.bones) {
      AddTube(renderer, bone.first, bone.second, s.radius, s.colour);
      AddSphere(renderer, bone.first, 1.6 * s.radius, {0.1, 0.1, 0.1});
      AddSphere(renderer, bone.second, 1.6 * s.radius, {0.1, 0.1, 0.1});
    }
  }
  if (scene.rig)
    for (const Camera& c : scene.rig->cameras) AddCamera(renderer, c);
  if (scene.draw_floor) AddFloorGrid(renderer, view.centre, 1.5);

  vtkCamera* camera = renderer->GetActiveCamera();
  const double az = view.azimuth_deg * kDeg, el = view.elevation_deg * kDeg;
  const Eigen::Vector3d eye =
      view.centre + view.distance * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetFocalPoint(view.centre.x(), view.centre.y(), view.centre.z());
  camera->SetViewUp(0, 0, 1);
  camera->SetViewAngle(35.0);
  renderer->ResetCameraClippingRange();

  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->SetMultiSamples(4);
  window->AddRenderer(renderer);
  window->Render();
  WritePng(window, png_path);
}

void WriteLinePlotPng(const std::string& title, const std::string& x_label, const std::string& y_label,
                      const std::vector<double>& x, const std::vector<PlotSeries>& series, int width, int height,
                      const std::string& png_path) {
  EnsureDisplay();
  vtkNew<vtkTable> table;
  vtkNew<vtkDoubleArray> xs;
  xs->SetName(x_label.c_str());
  table->AddColumn(xs);
  for (const PlotSeries& s : series) {
    vtkNew<vtkDoubleArray> col;
    col->SetName(s.name.c_str());
    table->AddColumn(col);
  }
  table->SetNumberOfRows(vtkIdType(x.size()));
  for (std::size_t r = 0; r < x.size(); ++r) {
    table->SetValue(vtkIdType(r), 0, x[r]);
    for (std::size_t c = 0; c < series.size(); ++c)
      table->SetValue(vtkIdType(r), vtkIdType(c + 1), r < series[c].values.size() ? series[c].values[r] : 0.0);
  }
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(width, height);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(title);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(x_label);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(y_label);
  chart->SetShowLegend(true);
  static const unsigned char palette[8][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40},
                                              {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};
  for (std::size_t c = 0; c < series.size(); ++c) {
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, vtkIdType(c + 1));
    const auto* p = palette[c % 8];
    line->SetColor(p[0], p[1], p[2], 255);
    line->SetWidth(2.0);
  }
  view->GetRenderWindow()->Render();
  WritePng(view->GetRenderWindow(), png_path);
}

}  // namespace hullcap::report
