list(APPEND SKYGVINS_CMD_DEPS skygvins::gnss)
