#pragma once
/// \file
/// Umbrella header of obspace::obstacle_space.

#include <obspace/obstacle_space/csv.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/frame.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/kde.hpp>
#include <obspace/obstacle_space/oracle.hpp>
#include <obspace/obstacle_space/polygon.hpp>
#include <obspace/obstacle_space/runtime.hpp>
#include <obspace/obstacle_space/samples.hpp>
#include <obspace/obstacle_space/space.hpp>
