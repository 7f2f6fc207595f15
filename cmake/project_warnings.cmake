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
  # Under AddressSanitizer Eigen uses its own offset ("handmade") aligned allocator. That is safe
  # because our copies of Eigen's functions are hidden (-fvisibility=hidden, CMakeLists.txt):
  # exported, they took the place of libgmsh's, and gmsh freed an offset pointer.
endif()
