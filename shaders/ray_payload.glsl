// The payload every ray of both pipelines carries (location 0): the class its closest
// hit gives and that hit's distance, which the tie rule's second ray starts from
// (surface_ties.glsl). A miss leaves t unwritten.
struct CtRayHit {
  uint cls;
  float t;
};
