# target_sources(radish_descriptor PRIVATE ...) for render/
