// Double dispatch on the concrete BSDF classes (declared in scene/bsdfs/*.h): BSDF::accept
// calls the one overload of visit() for its own class. Code above scene/ that needs more of a
// BSDF than the BSDF interface (the many-light evaluators' material bounds) reads it through a
// visitor, so that scene/ needs to know nothing of it. Every overload is pure: a new BSDF class
// does not build until each visitor handles it.
#pragma once

namespace ml {

class Conductor;
class Dielectric;
class Diffuse;
class Phong;
class Plastic;
class Principled;
class RoughConductor;
class RoughPlastic;
class ThinDielectric;
class TwoSided;

class BSDFVisitor {
 public:
  virtual void visit(const Conductor& bsdf) = 0;
  virtual void visit(const Dielectric& bsdf) = 0;
  virtual void visit(const Diffuse& bsdf) = 0;
  virtual void visit(const Phong& bsdf) = 0;
  virtual void visit(const Plastic& bsdf) = 0;
  virtual void visit(const Principled& bsdf) = 0;
  virtual void visit(const RoughConductor& bsdf) = 0;
  virtual void visit(const RoughPlastic& bsdf) = 0;
  virtual void visit(const ThinDielectric& bsdf) = 0;
  virtual void visit(const TwoSided& bsdf) = 0;

 protected:
  ~BSDFVisitor() = default;
};

}  // namespace ml
