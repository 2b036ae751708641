# Zernike moments: fast path against the reference and analytic values.
radish_add_test(zernike_test SOURCES zernike_test.cc LIBS radish_descriptor)
