# SPDX-License-Identifier: MIT
# Out-of-tree plug-ins of each kind (two policies, a visual system, an Oracle), built only
# against an installed curio.
cmake_minimum_required(VERSION 3.20)
project(curio_out_of_tree_plugins LANGUAGES CXX)
find_package(curio 3 REQUIRED)
curio_add_plugin(NAME first_unknown KIND policy SOURCES first_unknown_policy.cpp)
curio_add_plugin(NAME mlp_scored KIND policy SOURCES mlp_scored_policy.cpp LINK curio::nn)
curio_add_plugin(NAME box_colour KIND vision SOURCES box_colour_vision.cpp LINK curio::vision)
curio_add_plugin(NAME replaying KIND oracle SOURCES replaying_oracle.cpp LINK curio::clevr)
