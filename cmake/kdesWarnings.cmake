# Warning flags for the project's own targets (third-party headers come in as SYSTEM).
set(KDES_WARNING_FLAGS -Wall -Wextra -Wno-unknown-pragmas)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives inside Eigen reductions and PCL headers.
  list(APPEND KDES_WARNING_FLAGS -Wno-maybe-uninitialized)
endif()
if(KDES_WERROR)
  list(APPEND KDES_WARNING_FLAGS -Werror)
endif()

if(KDES_SANITIZE)
  # EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen stops trusting glibc's 16-byte malloc alignment
  # when it sees __SANITIZE_ADDRESS__ and switches to its offset-storing handmade allocator;
  # Debian's PCL (not instrumented) keeps plain malloc/free, so an aligned_allocator vector
  # grown by our code and freed inside libpcl_features becomes an invalid free. Pinning the
  # macro keeps both sides on the same allocator, as in the Release build.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

# Apply the project's warnings to a target.
function(kdes_target_warnings target)
  target_compile_options(${target} PRIVATE ${KDES_WARNING_FLAGS})
endfunction()
