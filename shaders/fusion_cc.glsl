// Union-find over the label image for 8-connected components (Playne and Hawick's GPU label
// equivalence): every label points at a pixel of the same component with a smaller or equal
// index; roots point at themselves; unions link the larger root to the smaller by atomicMin, so
// each component ends with its smallest pixel index as root whatever the thread order. Labels
// only ever decrease and stay inside their component, so a stale read is still a valid
// ancestor: plain loads are safe and the walk terminates.
#ifndef THERMOMAP_FUSION_CC_GLSL
#define THERMOMAP_FUSION_CC_GLSL

uint findRoot(uint x) {
  uint next = labels[x];
  while (next != x) {
    x = next;
    next = labels[x];
  }
  return x;
}

void unite(uint a, uint b) {
  while (true) {
    a = findRoot(a);
    b = findRoot(b);
    if (a == b) return;
    if (a < b) {
      uint tmp = a;
      a = b;
      b = tmp;
    }
    uint old = atomicMin(labels[a], b);
    if (old == a) return;
    a = old;
  }
}

#endif
