# Warnings (as errors) and sanitizers for the project's own targets only; third-party headers are
# included as SYSTEM through their imported targets and are not affected.
function(pararom_target_settings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
  if(PARAROM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

if(PARAROM_SANITIZE)
  # -O1: Eigen and the flow kernels are far too slow unoptimised; assertions stay on (Debug).
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Under AddressSanitizer Eigen switches to its own offset ("handmade") aligned allocator. The
  # out-of-line copy of Eigen::internal::aligned_malloc in our program then interposes the one
  # inside libgmsh, whose inlined aligned_free calls free() on the offset pointer (ASan:
  # "attempting free on address which was not malloc()-ed" while gmsh meshes). Keep plain malloc,
  # as in the Release build and in gmsh (x86-64 glibc and ASan return 16-byte aligned blocks;
  # Eigen asserts it).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
