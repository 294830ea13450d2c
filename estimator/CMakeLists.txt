# The core: math only, no threads, sockets or files of its own.
# Modules: common -> {camera, gnss} -> sky -> vio -> fusion. gnss and sky do not depend on each other.
skygvins_add_optional_subdirs(common camera gnss sky vio fusion)
