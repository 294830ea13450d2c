# Writes the QoS XML profile into a C++ source as a raw string literal.
file(READ ${IN} xml)
file(WRITE ${OUT} "// Generated from proto/qos/skygvins_qos.xml. Do not edit.\n#include \"proto/dds_bus.h\"\nnamespace skygvins::dds {\nconst char* EmbeddedQosXml() {\n  return R\"SKYGVINSQOS(${xml})SKYGVINSQOS\";\n}\n}  // namespace skygvins::dds\n")
