# radish_add_test(... LIBS radish_descriptor) for geometry/
