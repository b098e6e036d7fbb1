#pragma once
/// @file
/// The distributions the tests use (Boost.Math), computed in double throughout. Boost's default
/// policy promotes double to long double inside (x87 arithmetic, several times slower; the cost
/// is in docs/performance.md); in double its quantiles keep about 1e-15 relative, far below the
/// digits reported and any meaning of a critical value.

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace leverarm::stats {

using InDouble = boost::math::policies::policy<boost::math::policies::promote_double<false>>;
using ChiSquared = boost::math::chi_squared_distribution<double, InDouble>;
using FisherF = boost::math::fisher_f_distribution<double, InDouble>;
using Normal = boost::math::normal_distribution<double, InDouble>;
using StudentsT = boost::math::students_t_distribution<double, InDouble>;

}  // namespace leverarm::stats
