# Cross-compiling for 64-bit ARM Linux flight computers with Debian's g++-aarch64-linux-gnu
# (scripts/cross.sh). Executables run on the build machine through qemu-user
# (Debian's qemu-user-static), so ctest and gtest_discover_tests work unchanged.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Packages come by explicit <Pkg>_DIR: Eigen is header-only (the host's headers serve), and
# GoogleTest is built for aarch64 into a prefix of its own.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
find_program(URBANFLIGHT_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(URBANFLIGHT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${URBANFLIGHT_QEMU_AARCH64};-L;/usr/aarch64-linux-gnu")
endif()
