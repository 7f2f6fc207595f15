add_library(rans
  src/gmsh_io.cpp
  src/mesh.cpp)
target_include_directories(rans PUBLIC include PRIVATE src)
target_link_libraries(rans PRIVATE ${GMSH_LIBRARY})
target_include_directories(rans SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
pararom_target_settings(rans)
