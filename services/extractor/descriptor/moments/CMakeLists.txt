# radish_moments: Zernike moment magnitudes of the rendered views
# (spec §1.6). Images in, numbers out: no mesh, no graphics.
add_library(radish_moments STATIC zernike.cc)
target_link_libraries(radish_moments PUBLIC radish_record)
