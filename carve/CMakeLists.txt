# The carve module: voxel shape-from-silhouette carving (docs/carve.md). PCL, VTK and OpenMesh are
# private and each confined to one .cpp (surface_cloud_io.cpp, hull_mesh.cpp, mesh_io.cpp).
hullcap_add_module(NAME carve
  SOURCES carve_options.cpp silhouette_view.cpp dense_carver.cpp octree_carver.cpp carve_frameset.cpp
          hull_surface.cpp hull_mesh.cpp mesh_topology.cpp mesh_io.cpp surface_cloud_io.cpp point_file_header.cpp hull_accuracy.cpp
          session_carver.cpp carve_stage.cpp
  PUBLIC_DEPS hullcap_session Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb opencv_imgproc nlohmann_json::nlohmann_json
               OpenMeshCore pcl_common pcl_io
               VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore)
