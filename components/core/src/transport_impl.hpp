// Private implementation of omni/core/transport.hpp. This is the only place
// (with the middleware's .cpp files) that sees Fast DDS.
#pragma once

// The implementation in files of one concern each, in dependency order.
#include "fastdds.hpp"
#include "counters.hpp"
#include "type_support.hpp"
#include "endpoint.hpp"
#include "context_core.hpp"
#include "publisher_impl.hpp"
#include "subscription_impl.hpp"
#include "publish.hpp"
