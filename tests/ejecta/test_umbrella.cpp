// The umbrella header compiles on its own and its policy types satisfy their concepts.
#include <doctest/doctest.h>

#include <regolith/ejecta.hpp>

namespace ej = regolith::ejecta;
static_assert(ej::PrimarySource<ej::IsotropicPrimary>);
static_assert(ej::ZenithDistribution<ej::TruncatedGaussianZenith<ej::GaultWedekindPeak>>);
static_assert(ej::ZenithDistribution<ej::RaisedCosineZenith<ej::RivalMandevillePeak>>);
static_assert(ej::ZenithDistribution<ej::UniformZenith>);
static_assert(ej::AzimuthDistribution<ej::UniformAzimuth>);
static_assert(ej::AzimuthDistribution<ej::RaisedCosineAzimuth>);
static_assert(ej::AzimuthDistribution<ej::RivalMandevilleVariantAzimuth>);
static_assert(ej::SizeModel<ej::RegolithSizes>);

TEST_CASE("the ejecta umbrella header exposes the whole layer") { CHECK(ej::moon.radius == regolith::lunar::radius); }
