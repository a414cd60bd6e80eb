// junit.xml against the rules of the JUnit schema that Jenkins' xUnit plugin validates with
// (junit-10.xsd; GitHub's and GitLab's test reporters read the same elements): each element's
// required and allowed attributes, its allowed children, and the attribute types, written out
// below as a table from the schema's text, with no network. On top of the schema, what the
// issue asks of the file: a <testsuites> root, a timestamp and host name, counts that add up,
// and no empty attribute.

#include <cstddef>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include "tests/validate/sample_report.h"
#include "validate/report.h"

namespace stencilref::validate {
namespace {

using testing::hostileReport;
using testing::sampleReport;

/// An attribute's type in the schema: a plain string, or SUREFIRE_TIME (decimal seconds with an
/// optional fraction; thousands may be grouped with commas). Counts are xs:string in the schema;
/// the reporters read them as integers, so they are checked as such.
enum class Type { String, Time, Count, Timestamp };

struct Rule {
    std::set<std::string> required;
    std::map<std::string, Type> attributes;  ///< every allowed attribute (required included)
    std::set<std::string> children;          ///< allowed child elements
    bool text = false;                       ///< may hold text
};

const std::map<std::string, Rule>& schema() {
    static const std::map<std::string, Rule> rules = {
        {"testsuites",
         {{},
          {{"name", Type::String},
           {"time", Type::Time},
           {"tests", Type::Count},
           {"failures", Type::Count},
           {"errors", Type::Count}},
          {"testsuite"}}},
        {"testsuite",
         {{"name", "tests", "failures", "errors"},
          {{"name", Type::String},
           {"tests", Type::Count},
           {"failures", Type::Count},
           {"errors", Type::Count},
           {"group", Type::String},
           {"time", Type::Time},
           {"skipped", Type::Count},
           {"timestamp", Type::Timestamp},
           {"hostname", Type::String},
           {"id", Type::String},
           {"package", Type::String},
           {"file", Type::String},
           {"log", Type::String},
           {"url", Type::String}},
          {"testsuite", "properties", "testcase", "system-out", "system-err"}}},
        {"properties", {{}, {}, {"property"}}},
        {"property", {{"name", "value"}, {{"name", Type::String}, {"value", Type::String}}, {}}},
        {"testcase",
         {{"name"},
          {{"name", Type::String},
           {"time", Type::Time},
           {"classname", Type::String},
           {"group", Type::String}},
          {"skipped", "error", "failure", "rerunFailure", "rerunError", "flakyFailure",
           "flakyError", "system-out", "system-err"}}},
        {"failure", {{}, {{"type", Type::String}, {"message", Type::String}}, {}, true}},
        {"error", {{}, {{"type", Type::String}, {"message", Type::String}}, {}, true}},
        {"skipped", {{}, {{"type", Type::String}, {"message", Type::String}}, {}, true}},
        {"system-out", {{}, {}, {}, true}},
        {"system-err", {{}, {}, {}, true}},
    };
    return rules;
}

bool ofType(const std::string& value, Type type) {
    // SUREFIRE_TIME, as the schema's pattern: digits (commas grouping thousands), a fraction.
    static const std::regex time(R"((([0-9]{0,3},)*[0-9]{3}|[0-9]{0,3})*(\.[0-9]*)?)");
    // ISO 8601 without a zone, as Ant writes it and the stricter JUnit schemas require.
    static const std::regex timestamp(R"([0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2})");
    switch (type) {
        case Type::String:
            return true;
        case Type::Time:
            return std::regex_match(value, time);
        case Type::Count:
            return std::regex_match(value, std::regex("0|[1-9][0-9]*"));
        case Type::Timestamp:
            return std::regex_match(value, timestamp);
    }
    return false;
}

/// Every way `node` and its descendants break the rules, one line each.
void check(const pugi::xml_node& node, std::vector<std::string>& problems) {
    const std::string name = node.name();
    const auto rule = schema().find(name);
    if (rule == schema().end()) return problems.push_back("element <" + name + "> not allowed");
    for (const std::string& a : rule->second.required)
        if (!node.attribute(a.c_str())) problems.push_back("<" + name + "> lacks " + a);
    for (const pugi::xml_attribute& a : node.attributes()) {
        const auto type = rule->second.attributes.find(a.name());
        if (type == rule->second.attributes.end())
            problems.push_back("<" + name + "> has " + a.name() + ", not allowed");
        else if (std::string(a.value()).empty())
            problems.push_back("<" + name + "> has an empty " + a.name());
        else if (!ofType(a.value(), type->second))
            problems.push_back("<" + name + "> " + a.name() + "=\"" + a.value() +
                               "\" is not of its type");
    }
    for (const pugi::xml_node& child : node.children()) {
        if (child.type() == pugi::node_pcdata || child.type() == pugi::node_cdata) {
            if (!rule->second.text) problems.push_back("<" + name + "> holds text");
            continue;
        }
        if (child.type() != pugi::node_element) continue;
        if (!rule->second.children.count(child.name()))
            problems.push_back("<" + name + "> holds <" + child.name() + ">, not allowed");
        check(child, problems);
    }
}

/// The rules' breaches in junit.xml's text, and the parsed document.
std::vector<std::string> breaches(const std::string& xml, pugi::xml_document& doc) {
    // Whitespace-only text between elements is layout, not content.
    const pugi::xml_parse_result parsed = doc.load_string(xml.c_str());
    if (!parsed) return {std::string("not well-formed: ") + parsed.description()};
    std::vector<std::string> problems;
    const pugi::xml_node root = doc.document_element();
    if (std::string(root.name()) != "testsuites")
        problems.push_back(std::string("the root is <") + root.name() + ">");
    check(root, problems);
    return problems;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string out;
    for (const std::string& line : lines) out += line + "\n";
    return out;
}

std::size_t count(const pugi::xml_node& node, const char* attribute) {
    return std::stoul(node.attribute(attribute).value());
}

TEST(JunitSchema, TheSampleReportIsValidAndItsCountsAddUp) {
    pugi::xml_document doc;
    const std::vector<std::string> problems = breaches(reportJunit(sampleReport()), doc);
    EXPECT_TRUE(problems.empty()) << joined(problems);
    const pugi::xml_node root = doc.document_element();
    const pugi::xml_node suite = root.child("testsuite");
    ASSERT_TRUE(suite);
    EXPECT_FALSE(suite.next_sibling("testsuite"));
    // sampleReport: 3 rows (one fails, one errors) and 2 goldens; its start and host.
    EXPECT_EQ(count(suite, "tests"), 5u);
    EXPECT_EQ(count(suite, "failures"), 1u);
    EXPECT_EQ(count(suite, "errors"), 1u);
    EXPECT_EQ(count(suite, "skipped"), 0u);
    EXPECT_EQ(count(root, "tests"), 5u);
    EXPECT_STREQ(suite.attribute("timestamp").value(), "2026-12-18T09:30:05");
    EXPECT_STREQ(suite.attribute("hostname").value(), "ci-runner-7");
    std::size_t cases = 0, failures = 0, errors = 0;
    for (const pugi::xml_node& c : suite.children("testcase")) {
        ++cases;
        failures += c.child("failure") ? 1 : 0;
        errors += c.child("error") ? 1 : 0;
    }
    EXPECT_EQ(cases, 5u);
    EXPECT_EQ(failures, 1u);
    EXPECT_EQ(errors, 1u);
    // The golden checks' own times (0.42 s and 0.38 s), not 0.
    const pugi::xml_node golden = suite.find_child_by_attribute("testcase", "name", "golden/0");
    ASSERT_TRUE(golden);
    EXPECT_STREQ(golden.attribute("time").value(), "0.420");
    // Not sharded: no shard property at all, rather than an empty one.
    EXPECT_FALSE(suite.child("properties").find_child_by_attribute("property", "name", "shard"));
}

TEST(JunitSchema, HostileSkippedShardedAndUnknownStartsStayValid) {
    Report report = hostileReport();
    report.settings.shard = "2/3";
    report.rows[1].status = RowStatus::Skip;
    report.rows[1].message.clear();  // a skip without a message: no empty message attribute
    report.goldens[1].status = RowStatus::Fail;
    report.goldens[1].message = "differs";
    pugi::xml_document doc;
    std::vector<std::string> problems = breaches(reportJunit(report), doc);
    EXPECT_TRUE(problems.empty()) << joined(problems);
    const pugi::xml_node suite = doc.document_element().child("testsuite");
    EXPECT_EQ(count(suite, "skipped"), 1u);
    EXPECT_EQ(count(suite, "failures"), 2u);
    EXPECT_STREQ(suite.child("properties")
                     .find_child_by_attribute("property", "name", "shard")
                     .attribute("value")
                     .value(),
                 "2/3");

    // A report.json from before the start time and host name were kept: both left out.
    report.startedAt.clear();
    report.environment.hostname.clear();
    problems = breaches(reportJunit(report), doc);
    EXPECT_TRUE(problems.empty()) << joined(problems);
    EXPECT_FALSE(doc.document_element().child("testsuite").attribute("timestamp"));
    EXPECT_FALSE(doc.document_element().child("testsuite").attribute("hostname"));

    problems = breaches(reportJunit(Report{}), doc);
    EXPECT_TRUE(problems.empty()) << joined(problems);
}

TEST(JunitSchema, TheRulesCatchWhatTheSchemaForbids) {
    // The checker itself: each document breaks one rule of the schema.
    pugi::xml_document doc;
    EXPECT_EQ(breaches("<testsuite name='a' tests='1' failures='0' errors='0'/>", doc).size(), 1u);
    EXPECT_EQ(
        breaches("<testsuites><testsuite tests='1' failures='0' errors='0'/></testsuites>", doc)
            .size(),
        1u);
    EXPECT_EQ(breaches("<testsuites><testsuite name='a' tests='1' failures='0' errors='0' "
                       "shard=''/></testsuites>",
                       doc)
                  .size(),
              1u);
    EXPECT_EQ(breaches("<testsuites><testsuite name='a' tests='1' failures='0' errors='0' "
                       "time='1 s'/></testsuites>",
                       doc)
                  .size(),
              1u);
    EXPECT_EQ(breaches("<testsuites><testsuite name='a' tests='1' failures='0' errors='0'>"
                       "<testcase name='x'><property name='a' value='b'/></testcase>"
                       "</testsuite></testsuites>",
                       doc)
                  .size(),
              1u);
}

}  // namespace
}  // namespace stencilref::validate
