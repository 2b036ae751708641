# Zernike moment magnitudes of the rendered views (SPEC §1.6).
target_sources(radish_descriptor PRIVATE zernike.cc)
