# SPDX-License-Identifier: MIT
# An out-of-tree plug-in, built only against an installed curio.
cmake_minimum_required(VERSION 3.20)
project(first_unknown_policy LANGUAGES CXX)
find_package(curio 2 REQUIRED)
curio_add_plugin(NAME first_unknown KIND policy SOURCES first_unknown_policy.cpp)
curio_add_plugin(NAME mlp_scored KIND policy SOURCES mlp_scored_policy.cpp LINK curio::nn)
