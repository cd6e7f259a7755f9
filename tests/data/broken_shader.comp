#version 460
// Deliberately broken: the `shader_errors` test checks that the build's shader compiler fails on
// it and names this file and line 6.
layout(local_size_x_id = 0) in;
void main() {
  undeclared_variable = 1;
}
