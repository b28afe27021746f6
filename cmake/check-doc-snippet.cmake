# Fails unless the file SOURCE appears verbatim in the document DOC (a program the docs show
# must be the program the tests compile and run). Usage: cmake -DDOC=... -DSOURCE=... -P this
file(READ ${DOC} doc)
file(READ ${SOURCE} source)
string(FIND "${doc}" "${source}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${DOC} does not show ${SOURCE} as it is: copy the file into its code block")
endif()
message(STATUS "${DOC} shows ${SOURCE} verbatim")
