# Every package of the design card, found once here. Targets link only what they use;
# heavy ones (PCL, VTK, Aravis) are PRIVATE to the few libraries that need them.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco ximgproc)
# nanoflann does every nearest-neighbour search of the product (icp/point_tree.cpp).
find_package(nanoflann CONFIG REQUIRED)
# PCL: the product reads and writes point clouds (common, io: carve/surface_cloud_io.cpp). The tests'
# baseline (tests/support/pcl_baseline.cpp) adds registration and its KD-tree search, for which PCL's
# own configuration finds FLANN; the product build needs neither.
set(HULLCAP_PCL_COMPONENTS common io)
if(HULLCAP_BUILD_TESTS OR HULLCAP_BUILD_BENCHMARKS)
  list(APPEND HULLCAP_PCL_COMPONENTS kdtree search registration)
endif()
find_package(PCL 1.12 REQUIRED COMPONENTS ${HULLCAP_PCL_COMPONENTS})
find_package(OpenMesh CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersCore FiltersGeneral FiltersSources ImagingCore IOPLY IOGeometry IOImage
  RenderingCore RenderingOpenGL2 InteractionStyle RenderingFreeType RenderingAnnotation
  ChartsCore ViewsContext2D RenderingContextOpenGL2)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)  # the skeleton as OSC (studio_app/stream/osc_skeleton_sender.h)
find_package(ZLIB REQUIRED)  # silhouettes' PNGs (common/grey_png_encode.h)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # fast PNG decoding (common/png_fast_decode.h)
# PNG and JPEG encoding and decoding (common/image_codec.h): the product links no opencv_imgcodecs
# (its dependencies double the start-up time); the tests use imgcodecs as the reference.
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
if(HULLCAP_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
if(HULLCAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HULLCAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
