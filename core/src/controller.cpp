#include "trackstation/core/controller.hpp"
