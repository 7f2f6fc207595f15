add_library(rans
  src/block_sparse.cpp
  src/coarse_correction.cpp
  src/canopy_mesh.cpp
  src/discretisation.cpp
  src/flux.cpp
  src/gmsh_io.cpp
  src/loads.cpp
  src/mesh.cpp
  src/mesh_motion.cpp
  src/steady_solver.cpp
  src/structured_meshes.cpp
  src/unsteady_solver.cpp
  src/vtk_output.cpp)
target_include_directories(rans PUBLIC include PRIVATE src)
target_link_libraries(rans PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE ${GMSH_LIBRARY})
target_include_directories(rans SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
pararom_target_settings(rans)
