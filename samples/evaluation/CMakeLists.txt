# SPDX-License-Identifier: MIT
# The evaluation runner (docs/DESIGN.md#evaluation): cinetrack and the baseline camera systems played
# through the scenes, measured by probes of the runner's own. Like every sample it reaches
# cinetrack through the C ABI only: the cinetrack shared library and
# cinetrack_samples_common, never cinetrack_sdk.
add_library(cinetrack_evaluation STATIC
  CameraSystem.cpp
  CinetrackCamera.cpp
  DeoccluderCamera.cpp
  EvaluationRun.cpp
  FollowCamera.cpp
  Framing.cpp
  LocalSamplerCamera.cpp
  MatrixReport.cpp
  OrbitScenario.cpp
  ParameterReader.cpp
  ProgressBar.cpp
  RunMetrics.cpp
  SceneQueries.cpp
  SpringArmCamera.cpp
  VisibilityProbe.cpp)
target_link_libraries(cinetrack_evaluation
  PUBLIC cinetrack_samples_common cinetrack nlohmann_json::nlohmann_json Eigen3::Eigen
  # Rendered frames when samples/render is built (it may be added after this folder).
  PRIVATE $<TARGET_NAME_IF_EXISTS:cinetrack_samples_render>)
target_compile_definitions(cinetrack_evaluation PRIVATE
  $<$<TARGET_EXISTS:cinetrack_samples_render>:CINETRACK_EVALUATION_HAS_RENDERER=1>
  # matrix.json names the commit the program was built from.
  CINETRACK_EVALUATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cinetrack_target_defaults(cinetrack_evaluation)

add_executable(cinetrack_evaluate main.cpp)
target_link_libraries(cinetrack_evaluate PRIVATE cinetrack_evaluation)
cinetrack_target_defaults(cinetrack_evaluate)
