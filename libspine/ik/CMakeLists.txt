# libspine/ik: sources of the ik domain (none yet).
