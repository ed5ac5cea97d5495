# SPDX-License-Identifier: MIT
# docs/tutorial.md, "Your first baseline": a policy built against an installed curio.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<where curio is installed>
#   cmake --build build
cmake_minimum_required(VERSION 3.20)
project(most_uncertain_policy LANGUAGES CXX)
find_package(curio 3 REQUIRED)
# One line per plug-in: the library is build/libcurio_policy_most_uncertain.so.
curio_add_plugin(NAME most_uncertain KIND policy SOURCES most_uncertain_policy.cpp)
