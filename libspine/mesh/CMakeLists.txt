# libspine/mesh: sources of the mesh domain (none yet).
