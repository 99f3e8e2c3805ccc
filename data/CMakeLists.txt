# Bundled data: the ARMAR-III-like robot (data/robots/armar3) and generated objects (data/objects).
