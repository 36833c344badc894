#pragma once

// The one place MRS includes Asio. Boost 1.74's Asio under C++20 needs <utility> first
// (boost/asio/awaitable.hpp uses std::exchange without including it).
#include <utility>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/defer.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
