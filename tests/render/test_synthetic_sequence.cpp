#include "render_fixtures.hpp"
#include "test_support.hpp"
