# Cross build for 64-bit ARM Linux (Raspberry Pi 4/5, Jetson, NXP i.MX8 boards) with Debian's
# g++-aarch64-linux-gnu. kinstack::core needs only Eigen's headers, which are the same for every
# architecture, so the host's are used; there is nothing else to find:
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DKINSTACK_WITH_URDF=OFF -DKINSTACK_BUILD_TESTS=OFF
#   cmake --build build-aarch64
#   qemu-aarch64 -L /usr/aarch64-linux-gnu build-aarch64/examples/firmware/firmware_loop
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(KINSTACK_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${KINSTACK_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${KINSTACK_CROSS_TRIPLE}-g++)
# Libraries and programs come from the target's sysroot only; packages (Eigen's CMake
# config, header-only) may come from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${KINSTACK_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# How ctest or a script runs the target's programs on the build machine.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/${KINSTACK_CROSS_TRIPLE})
