# RANS <-> structure coupling: moving bodies in the flow, forced and free runs, their analysis.
add_library(coupling
  src/body_flow.cpp
  src/free_pitch.cpp)
target_include_directories(coupling PUBLIC include PRIVATE src)
target_link_libraries(coupling PUBLIC rans dynamics datasets Eigen3::Eigen)
pararom_target_settings(coupling)
