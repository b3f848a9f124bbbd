# skeleton/: the body model every stage after carving shares (kinematic model, humanoid layout, body
# pose and forward kinematics, the body template and its file). The scan-to-template builder is its
# own library in skeleton/scan/ (only the app and the tests use it).
hullcap_add_module(NAME skeleton
  SOURCES body_pose.cpp body_template.cpp forward_kinematics.cpp humanoid.cpp joint_rotation.cpp
          kinematic_model.cpp template_io.cpp
  PUBLIC_DEPS hullcap_common Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
