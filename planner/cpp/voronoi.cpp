// The segment Voronoi diagram of vigil's roadmaps through Boost.Polygon (header-only, Debian's
// libboost-dev): Fortune's sweep on integer segments with lazy, then exact, predicates.
//
// vigil_segment_voronoi builds the diagram of `n` segments (x0, y0, x1, y1 each, integer units,
// crossing or overlapping only at shared end points) and hands every finite primary edge to
// `sink` once, as the indices and coordinates of its two vertices, in the diagram's edge order.
// It returns 0, or 1 when Boost threw (nothing is reported past the throw).

#include <boost/polygon/voronoi.hpp>

#include <cstddef>
#include <cstdint>

namespace {

struct Segment {
  std::int32_t x0, y0, x1, y1;
};

}  // namespace

namespace boost {
namespace polygon {

template <>
struct geometry_concept<Segment> {
  typedef segment_concept type;
};

template <>
struct segment_traits<Segment> {
  typedef std::int32_t coordinate_type;
  typedef point_data<std::int32_t> point_type;
  static point_type get(const Segment& s, direction_1d dir) {
    return dir.to_int() ? point_type(s.x1, s.y1) : point_type(s.x0, s.y0);
  }
};

}  // namespace polygon
}  // namespace boost

extern "C" {

typedef void (*vigil_edge_sink)(void* ctx, std::size_t a, double ax, double ay, std::size_t b,
                                double bx, double by);

int vigil_segment_voronoi(const std::int32_t* coords, std::size_t n, vigil_edge_sink sink,
                          void* ctx) {
  try {
    const Segment* segments = reinterpret_cast<const Segment*>(coords);
    boost::polygon::voronoi_diagram<double> diagram;
    boost::polygon::construct_voronoi(segments, segments + n, &diagram);
    if (diagram.vertices().empty()) return 0;
    const auto* first = &diagram.vertices()[0];
    for (const auto& edge : diagram.edges()) {
      // Twins are stored side by side: keep the first of each pair.
      if (!edge.is_primary() || !edge.is_finite() || edge.twin() < &edge) continue;
      const auto* a = edge.vertex0();
      const auto* b = edge.vertex1();
      sink(ctx, static_cast<std::size_t>(a - first), a->x(), a->y(),
           static_cast<std::size_t>(b - first), b->x(), b->y());
    }
    return 0;
  } catch (...) {
    return 1;
  }
}

}  // extern "C"
