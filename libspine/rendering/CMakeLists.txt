# libspine/rendering: sources of the rendering domain (none yet).
