#pragma once
//! Umbrella header of veloce-rt.

#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/params.hpp>
#include <veloce/plant.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>
